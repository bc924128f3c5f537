"""The habitat-sim backend: :class:`HabitatWorld` on HM3D with InstanceImageNav v3 episodes.

Modules: :mod:`~t2nav.worlds.habitat.world` (the World), ``install`` (habitat-sim's install
check and lazy import), ``categories`` (HM3D-Semantics names -> the kit's goal categories)
and ``sensors`` (the temporary goal-image sensors). habitat-sim is imported only when a
:class:`HabitatWorld` is built, so this package imports everywhere.

Introduced in notebook 05.
"""

from __future__ import annotations

from t2nav.worlds.habitat.install import INSTALL_HINT, habitat_available, import_habitat_sim
from t2nav.worlds.habitat.world import HabitatWorld

__all__ = ["INSTALL_HINT", "HabitatWorld", "habitat_available", "import_habitat_sim"]
