"""Ground-truth revisits of an episode and how many loop detections match them.

Computed after the episode from the world positions of its record (never shown to the agent),
so that TSLC's detections can be scored as a detector (precision and recall per
configuration, :mod:`t2nav.evaluation.reporting.stops_loops`).

The definition is :mod:`t2nav.topology.revisits`'s, the one ``t2nav calibrate`` chooses
TSLC's settings with (one radius, gap, excursion and window, so calibration and evaluation
agree by construction):

- **Revisit step** ``t`` (:func:`t2nav.topology.revisits.true_revisits`): the agent is within
  ``REVISIT_RADIUS_M`` (r = 1.0 m, horizontal) of its position at an earlier step
  ``s <= t - MIN_GAP_STEPS`` (k = 30) and had been farther than ``AWAY_M`` (2.0 m) from that
  position at some step between them.
- **True loop event**: a maximal run of consecutive revisit steps.
- A **detection** at step ``t`` is **true** when a revisit step lies in
  ``(t - TSLCConfig.interval_steps, t]`` (10 steps, the signature interval:
  :func:`t2nav.topology.revisits.decision_labels`); an event is **detected** when one of its
  steps lies in such a window of some detection.

Agent step ``t`` acts from ``positions[t]`` (the record holds the start first).

Introduced in notebook 06.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from t2nav.topology.config import TSLCConfig
from t2nav.topology.revisits import (
    AWAY_M,
    MIN_GAP_STEPS,
    REVISIT_RADIUS_M,
    decision_labels,
    true_revisits,
)

__all__ = ["LoopTruth", "loop_events", "loop_truth", "revisit_steps"]


@dataclass(frozen=True)
class LoopTruth:
    """Loop ground truth of one episode and the score of its detections.

    Attributes
    ----------
    revisit_steps : (m,) int, the revisit steps
    events : list of (first step, last step), the true loop events
    detections : int, loop detections made
    detections_true : int, detections with a revisit step in their window
    events_detected : int, events with a step in the window of some detection

    Introduced in notebook 06.
    """

    revisit_steps: np.ndarray
    events: list[tuple[int, int]]
    detections: int
    detections_true: int
    events_detected: int


def _xz(positions) -> np.ndarray:
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"positions must be (T, 2) or (T, 3) metres, got shape {p.shape}")
    return p[:, [0, 2]] if p.shape[1] == 3 else p


def revisit_steps(
    positions,
    radius_m: float = REVISIT_RADIUS_M,
    min_gap: int = MIN_GAP_STEPS,
    away_m: float = AWAY_M,
) -> np.ndarray:
    """Steps at which the agent returns to a place it left (see the module docstring).

    Parameters
    ----------
    positions : (T + 1, 3) world positions in metres (y up; x and z are horizontal), or
        (T + 1, 2) horizontal positions

    Returns
    -------
    (m,) int64, sorted revisit steps

    Introduced in notebook 06.
    """
    rv = true_revisits(_xz(positions), r=radius_m, k=min_gap, away=away_m)
    return np.flatnonzero(rv).astype(np.int64)


def loop_events(steps: Sequence[int]) -> list[tuple[int, int]]:
    """Maximal runs of consecutive steps, as (first, last). Introduced in notebook 06."""
    out: list[tuple[int, int]] = []
    for t in sorted(int(x) for x in steps):
        if out and t == out[-1][1] + 1:
            out[-1] = (out[-1][0], t)
        else:
            out.append((t, t))
    return out


def loop_truth(
    positions, detection_steps: Sequence[int], window: int = TSLCConfig.interval_steps
) -> LoopTruth:
    """Ground-truth revisits of ``positions`` and the match of ``detection_steps`` to them.

    Parameters
    ----------
    positions : (T + 1, 3) world positions in metres, the start first
    detection_steps : steps ``t`` of the loop detections (``LoopEvent.t``)
    window : int, a detection at ``t`` matches the revisits of ``(t - window, t]``

    Introduced in notebook 06.
    """
    xz = _xz(positions)
    rv = true_revisits(xz)
    rev = np.flatnonzero(rv).astype(np.int64)
    events = loop_events(rev)
    det = np.asarray(sorted(int(t) for t in detection_steps), dtype=np.int64)
    true = int(decision_labels(rv, det, window).sum()) if det.size else 0
    hit = np.zeros(len(rv), dtype=bool)  # steps inside some detection's window
    for t in np.clip(det, -1, len(rv) - 1):  # clipped as decision_labels clips
        hit[max(int(t) - window + 1, 0) : int(t) + 1] = True
    hit &= rv
    detected = sum(bool(hit[a : b + 1].any()) for a, b in events)
    return LoopTruth(rev, events, int(det.size), true, int(detected))
