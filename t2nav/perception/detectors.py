"""The oracle detector built on the world's id image, and :func:`make_detector` (the registry).

The agent only ever sees :class:`~t2nav.perception.types.Detection` objects: a boolean mask, a
category label and a score. **No world instance id leaves this module.** Mask order within a
frame is arbitrary (here: the raster position of each mask's first pixel), so which detection
is which object across frames, and which one is the goal instance, must be inferred from
positions and features by the scene graph, TeRM and verification.

Choices
-------
- The oracle detector needs the category of each world id. The world supplies that table
  (``Truth.categories``, which reaches the agent through its
  :class:`~t2nav.core.oracle.TruthChannel` and is given to :meth:`OracleDetector.set_categories`
  per episode);
  ids missing from it (walls, floor) are not objects. Every result table states that
  perception is oracle masks + labels.
- Masks smaller than ``min_pixels`` (default 0.15% of the frame) are dropped: a learned
  detector would not report them either, and their depth is unreliable.
- Ordering by first pixel makes the output invariant to any relabelling of world ids, which
  is what ``tests/test_perception_detectors.py`` checks.
- Detectors are looked up by ``DetectorConfig.name`` in the registry
  (:mod:`t2nav.perception.components`): the learned detector
  (:func:`t2nav.perception.learned.detector.learned_detector`, torch, imported on first use)
  reads RGB only, so ``instance_ids`` may be None and the world need not render the id pass.
  Any other detector plugs in by implementing :class:`~t2nav.perception.types.Detector`.

Introduced in notebook 04.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from t2nav.core.registry import lookup
from t2nav.perception.config import DetectorConfig
from t2nav.perception.types import Detection, Detector

__all__ = ["OracleDetector", "make_detector", "oracle_detector"]


class OracleDetector:
    """Masks and category labels from an instance-id image; never the ids themselves.

    Parameters
    ----------
    categories : mapping int -> str, optional
        World id to category name; can be (re)set per episode with :meth:`set_categories`.
    min_pixels : int or None
        Drop masks smaller than this; default 0.15% of the frame.

    Introduced in notebook 04.
    """

    #: The oracle reads the world's id image (:class:`~t2nav.perception.types.Detector`).
    reads_ids = True

    def __init__(self, categories: Mapping[int, str] | None = None, min_pixels=None) -> None:
        self._cat: dict[int, str] = {}
        self.min_pixels = min_pixels
        if categories is not None:
            self.set_categories(categories)

    def set_categories(self, categories: Mapping[int, str]) -> None:
        """Set the id -> category table (a copy is kept)."""
        self._cat = {int(k): str(v) for k, v in dict(categories).items() if int(k) != 0}

    def detect(self, rgb, depth, instance_ids) -> list[Detection]:
        """Detections in one frame, ordered by the raster index of each mask's first pixel.

        Parameters
        ----------
        rgb : (H, W, 3) uint8 (unused by the oracle)
        depth : (H, W) float metres (unused by the oracle)
        instance_ids : (H, W) int, world ids, 0 = nothing

        Returns
        -------
        list of Detection
        """
        if instance_ids is None:
            raise ValueError("OracleDetector needs instance_ids, got None")
        ids = np.asarray(instance_ids)
        if ids.ndim != 2:
            raise ValueError(f"instance_ids must have shape (H, W), got {ids.shape}")
        min_px = self.min_pixels
        if min_px is None:
            min_px = max(int(0.0015 * ids.size), 4)
        flat = ids.ravel()
        uniq, first, counts = np.unique(flat, return_index=True, return_counts=True)
        out = []
        for i in np.argsort(first, kind="stable"):
            wid = int(uniq[i])
            if wid == 0 or wid not in self._cat or counts[i] < min_px:
                continue
            out.append((int(first[i]), Detection(mask=ids == wid, label=self._cat[wid])))
        return [d for _, d in out]


def oracle_detector(config: DetectorConfig) -> OracleDetector:
    """The registered ``"oracle"`` detector (its categories are set per episode).

    Introduced in notebook 04.
    """
    return OracleDetector()


def make_detector(config: DetectorConfig | None = None) -> Detector:
    """The detector registered as ``config.name`` (default :class:`DetectorConfig`), built.

    Raises
    ------
    ValueError
        For the learned detector: weights missing, corrupt or failing their checksum (the
        message names the file).

    Introduced in notebook 04.
    """
    config = config if config is not None else DetectorConfig()
    return lookup("detector", config.name)(config)
