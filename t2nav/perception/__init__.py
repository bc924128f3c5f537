"""Perception: detectors (masks + labels per frame) and image encoders for object crops.

Importing the package registers its components (:mod:`t2nav.perception.components`), so
``DetectorConfig`` / ``EncoderConfig`` names can be looked up.
"""

from __future__ import annotations

from t2nav.perception import components  # noqa: F401  (registers the detectors and encoders)
