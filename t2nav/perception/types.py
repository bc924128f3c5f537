"""What a detector returns and what the agent needs from one: :class:`Detection`, :class:`Detector`.

Both the oracle (:mod:`t2nav.perception.detectors`) and the learned detector
(:mod:`t2nav.perception.learned.detector`) import these from here, so neither imports the
other.

Introduced in notebook 04.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Detection", "Detector"]


@dataclass
class Detection:
    """One object seen in one frame.

    Attributes
    ----------
    mask : (H, W) bool
    label : str, category name
    score : float, detector confidence in [0, 1] (1 for the oracle)

    Introduced in notebook 04.
    """

    mask: np.ndarray
    label: str
    score: float = 1.0

    @property
    def area(self) -> int:
        return int(self.mask.sum())

    def bbox(self) -> tuple[int, int, int, int]:
        """(row0, col0, row1, col1), half-open, of the mask."""
        rows = np.flatnonzero(self.mask.any(axis=1))
        cols = np.flatnonzero(self.mask.any(axis=0))
        return int(rows[0]), int(cols[0]), int(rows[-1]) + 1, int(cols[-1]) + 1


@runtime_checkable
class Detector(Protocol):
    """What the agent needs from an object detector.

    ``reads_ids`` is True only for a detector that reads the world's id image (the oracle):
    the agent then gives it the world's id pass and the episode's category table
    (``set_categories``), both from the :class:`~t2nav.core.contracts.Truth` of its
    :class:`~t2nav.core.oracle.TruthChannel`; any other detector is given
    ``instance_ids=None`` and never sees the truth. For the goal image ``depth`` is None
    unless the detector reads ids (the goal of an episode is an RGB image).

    Introduced in notebook 04.
    """

    reads_ids: bool

    def detect(
        self, rgb: np.ndarray, depth: np.ndarray, instance_ids: np.ndarray | None
    ) -> list[Detection]: ...
