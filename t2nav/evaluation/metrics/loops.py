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

Those are the **lenient** figures. Issue 18 adds the **primary** ones, which separate wasted
exploration from purposeful returns (the final guess goes back to its candidate; a rejected
candidate is approached again):

- Each revisit step is labelled with the agent's **mode** at that step (``StepRecord.mode``:
  exploring, approaching, verifying, final_guess; the last position, after the last action,
  takes the last step's mode). Revisit steps split into **mode events**: maximal runs of
  consecutive revisit steps in one mode (``events_by_mode``; their sum is at least the
  number of lenient events, as a run that changes mode splits).
- A detection is **strictly true** when a revisit step made while **exploring** lies in its
  window within ``r`` (= ``REVISIT_RADIUS_M``, 1.0 m, the return radius of the revisit
  definition and the success distance) of the place it matched: the world position of its
  matched signature's step (``LoopEvent.matched_step``; the signature was taken there).
- An exploring event is **detected** (strictly) when one of its steps is such a strict hit of
  some detection.

Primary precision = strict true detections / detections; primary recall = strictly detected
exploring events / exploring events.

Agent step ``t`` acts from ``positions[t]`` (the record holds the start first).

Introduced in notebook 06.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from t2nav.agent.log import loop_event
from t2nav.core.record import LEGACY_MODE, MODES, EpisodeRecord
from t2nav.topology.config import TSLCConfig
from t2nav.topology.diagnostics import replay
from t2nav.topology.revisits import (
    AWAY_M,
    MIN_GAP_STEPS,
    REVISIT_RADIUS_M,
    decision_labels,
    strict_labels,
    true_revisits,
)

__all__ = [
    "DETECTION_FIELDS",
    "LoopTruth",
    "detection_fields",
    "loop_events",
    "loop_truth",
    "position_modes",
    "record_loop_truth",
    "replayed_loop_truth",
    "revisit_steps",
]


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
    events_by_mode : dict mode -> int, mode events (None without modes)
    events_exploring : int, exploring mode events (None without modes)
    events_detected_exploring : int, exploring events strictly detected (None without
        modes or matched steps)
    detections_true_strict : int, strictly true detections (None without modes or matched
        steps)

    Introduced in notebook 06.
    """

    revisit_steps: np.ndarray
    events: list[tuple[int, int]]
    detections: int
    detections_true: int
    events_detected: int
    events_by_mode: dict[str, int] | None = None
    events_exploring: int | None = None
    events_detected_exploring: int | None = None
    detections_true_strict: int | None = None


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
    positions,
    detection_steps: Sequence[int],
    window: int = TSLCConfig.interval_steps,
    matched_steps: Sequence[int] | None = None,
    modes: Sequence[str] | None = None,
) -> LoopTruth:
    """Ground-truth revisits of ``positions`` and the match of ``detection_steps`` to them.

    Parameters
    ----------
    positions : (T + 1, 3) world positions in metres, the start first
    detection_steps : steps ``t`` of the loop detections (``LoopEvent.t``)
    window : int, a detection at ``t`` matches the revisits of ``(t - window, t]``
    matched_steps : steps of the detections' matched signatures (``LoopEvent.matched_step``),
        optional; with ``modes``, the strict figures
    modes : (T + 1,) str, the agent's mode at each position (:func:`position_modes`),
        optional; the mode events

    Introduced in notebook 06.
    """
    xz = _xz(positions)
    rv = true_revisits(xz)
    rev = np.flatnonzero(rv).astype(np.int64)
    events = loop_events(rev)
    order = np.argsort(np.asarray(detection_steps, dtype=np.int64), kind="stable")
    det = np.asarray(detection_steps, dtype=np.int64)[order]
    true = int(decision_labels(rv, det, window).sum()) if det.size else 0
    hit = np.zeros(len(rv), dtype=bool)  # steps inside some detection's window
    for t in np.clip(det, -1, len(rv) - 1):  # clipped as decision_labels clips
        hit[max(int(t) - window + 1, 0) : int(t) + 1] = True
    hit &= rv
    detected = sum(bool(hit[a : b + 1].any()) for a, b in events)
    out = LoopTruth(rev, events, int(det.size), true, int(detected))
    if modes is None:
        return out
    modes = [str(m) for m in modes]
    if len(modes) != len(rv):
        raise ValueError(f"loop_truth: {len(modes)} modes for {len(rv)} positions")
    by_mode = {m: 0 for m in MODES}
    for a, b in events:
        for k in range(a, b + 1):
            if k == a or modes[k] != modes[k - 1]:
                by_mode[modes[k]] = by_mode.get(modes[k], 0) + 1
    explore = rv & (np.asarray(modes) == "exploring")
    ex_events = loop_events(np.flatnonzero(explore))
    out = dataclasses.replace(out, events_by_mode=by_mode, events_exploring=len(ex_events))
    if matched_steps is None:
        return out
    matched = np.asarray(matched_steps, dtype=np.int64)[order]
    if matched.shape != det.shape:
        raise ValueError(f"loop_truth: {matched.size} matched steps for {det.size} detections")
    strict = strict_labels(explore, xz, det, matched, window)
    shit = np.zeros(len(rv), dtype=bool)  # exploring revisit steps strictly hit
    for t, m in zip(np.clip(det, -1, len(rv) - 1), matched):
        if not 0 <= m < len(rv):
            continue
        u = np.arange(max(int(t) - window + 1, 0), int(t) + 1)
        u = u[explore[u]]
        shit[u[np.hypot(*(xz[u] - xz[m]).T) <= REVISIT_RADIUS_M]] = True
    found = sum(bool(shit[a : b + 1].any()) for a, b in ex_events)
    return dataclasses.replace(
        out, events_detected_exploring=int(found), detections_true_strict=int(strict.sum())
    )


def position_modes(record: EpisodeRecord) -> list[str]:
    """The agent's mode at each of the record's ``T + 1`` positions: step ``t``'s mode for
    ``positions[t]``, the last step's for the final position. An agent whose log has no step
    entries (a scripted agent) gets :data:`~t2nav.core.record.LEGACY_MODE` everywhere: its
    modes are unknown, not guessed.

    Introduced in notebook 06.
    """
    modes = [s.mode for s in record.agent.steps]
    if not modes:
        return [LEGACY_MODE] * len(record.positions)
    return modes + [modes[-1]]


#: Result-line fields (schema 5) that say what TSLC's detections matched (issue 27).
DETECTION_FIELDS = ("loop_detections_previous", "loop_detections_zero")


def detection_fields(record: EpisodeRecord, interval_steps: int) -> dict[str, int]:
    """How many of the episode's TSLC detections matched the previous signature
    (``t - matched_step == interval_steps``) and how many lay at distance exactly 0.

    With ``loop_detections`` of the line they give the two shares of
    :func:`t2nav.topology.diagnostics.detection_diagnostics`: a detection that only says "the
    diagram has not changed" matches its previous signature at distance 0.

    Introduced in notebook 08.
    """
    ev = record.agent.loop_detections
    return {
        "loop_detections_previous": sum(
            int(e.t) - int(e.matched_step) == int(interval_steps) for e in ev
        ),
        "loop_detections_zero": sum(float(e.distance) == 0.0 for e in ev),
    }


def record_loop_truth(record: EpisodeRecord, window: int = TSLCConfig.interval_steps) -> LoopTruth:
    """:func:`loop_truth` of an episode record: its positions, detections, matched steps and
    step modes.

    Introduced in notebook 06.
    """
    ev = record.agent.loop_detections
    return loop_truth(
        record.positions,
        [e.t for e in ev],
        window,
        matched_steps=[e.matched_step for e in ev],
        modes=position_modes(record),
    )


def replayed_loop_truth(
    record: EpisodeRecord, tslc: TSLCConfig, window: int = TSLCConfig.interval_steps
) -> tuple[LoopTruth, list]:
    """:func:`record_loop_truth` of the detections ``tslc`` makes on this episode's path.

    The record's agent poses (``StepRecord.pose``, one per step) are replayed offline through a
    detector of configuration ``tslc`` (:func:`t2nav.topology.diagnostics.replay`); the path
    stays the one the run took, so this scores a detector, not the agent it would drive
    (issue 27: cumulative against segments detections on the same trajectories).

    Returns
    -------
    (LoopTruth, list of LoopEvent): the strict and lenient scores, and the replayed detections.

    Introduced in notebook 03.
    """
    poses = np.array([s.pose for s in record.agent.steps], dtype=float).reshape(-1, 3)
    det = replay(poses, tslc)
    events = [loop_event(t, res) for t, _, res in det.history if res.detected]
    agent = dataclasses.replace(record.agent, loop_detections=events)
    return record_loop_truth(dataclasses.replace(record, agent=agent), window), events
