"""Navigation: distance-field planning and the decisions that turn scores into actions.

Importing the package registers its loop responses (:mod:`t2nav.navigation.components`).
"""

from __future__ import annotations

from t2nav.navigation import components  # noqa: F401  (registers the loop responses)
