"""Do TSLC's detections mean loops? The two diagnostics of issue 27, and a replay.

A detection that matches the signature computed one interval earlier, or matches at distance
exactly 0, says that the diagram has not changed, not that the agent came back: a cumulative
diagram contains its previous one, and when the last ``interval_steps`` poses added no cycle
the two are equal (notebook 03). Of the 1,871 detections of the shipped ``full`` runs (cumulative
mode, no exclusion of recent signatures) 49% matched the previous signature and 60% were at
distance 0.

- :func:`detection_diagnostics`: the share of detections matching the previous signature
  (``t - matched_step == interval_steps``), the share at distance 0, and the median distance
  from the agent to the matched place, from ``(t, matched_step, distance)`` triples (a
  detector's :func:`history_detections`, or a run's :class:`t2nav.core.record.LoopEvent` s).
- :func:`replay`: run a detector over a recorded trajectory, one pose per step.

Introduced in notebook 03.
"""

from __future__ import annotations

import numpy as np

from t2nav.topology.config import TSLCConfig
from t2nav.topology.detector import LoopDetector

__all__ = ["detection_diagnostics", "history_detections", "replay"]


def replay(poses, config: TSLCConfig | None = None, **overrides) -> LoopDetector:
    """A detector fed ``poses`` one per step (step = row index).

    Parameters
    ----------
    poses : (n, 3) float array of (x, y, theta), metres and radians
    config : TSLCConfig, optional; ``overrides`` replace its fields

    Returns
    -------
    LoopDetector, its ``history`` holding every signature step's result.

    Introduced in notebook 03.
    """
    arr = np.asarray(poses, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"replay: poses must have shape (n, 3), got {arr.shape}")
    det = LoopDetector(config, **overrides)
    for t in range(arr.shape[0]):
        det.update(arr[t], t)
    return det


def history_detections(detector: LoopDetector) -> list[tuple[int, int, float, float]]:
    """``(t, matched_step, distance, metres to the matched place)`` of each detection.

    Introduced in notebook 03.
    """
    out = []
    for t, pos, res in detector.history:
        if res.detected:
            m = res.match
            far = float(np.hypot(*(np.asarray(m["position"]) - np.asarray(pos))))
            out.append((int(t), int(m["step"]), float(m["distance"]), far))
    return out


def detection_diagnostics(
    detections, interval_steps: int = TSLCConfig.interval_steps
) -> dict[str, float | int | None]:
    """The share of detections that match the previous signature, and at distance 0.

    Parameters
    ----------
    detections : iterable of ``(t, matched_step, distance)`` or ``(t, matched_step, distance,
        metres to the matched place)``; ``LoopEvent`` objects are read by their fields
        (``t``, ``matched_step``, ``distance``; no metres)
    interval_steps : int, the signature interval (the previous signature is this many steps
        back)

    Returns
    -------
    dict with ``detections`` (count), ``share_previous`` (``t - matched_step ==
    interval_steps``), ``share_zero`` (``distance == 0``; records round to 4 decimals),
    ``median_steps_back`` and ``median_matched_m`` (None when unknown or no detection).

    Introduced in notebook 03.
    """
    rows = []
    for d in detections:
        if hasattr(d, "matched_step"):
            rows.append((int(d.t), int(d.matched_step), float(d.distance), None))
        else:
            t, s, dist, *rest = d
            rows.append((int(t), int(s), float(dist), float(rest[0]) if rest else None))
    n = len(rows)
    if n == 0:
        return {
            "detections": 0,
            "share_previous": None,
            "share_zero": None,
            "median_steps_back": None,
            "median_matched_m": None,
        }
    back = np.array([t - s for t, s, _, _ in rows])
    dist = np.array([r[2] for r in rows])
    metres = [r[3] for r in rows if r[3] is not None]
    return {
        "detections": n,
        "share_previous": float(np.mean(back == int(interval_steps))),
        "share_zero": float(np.mean(dist == 0.0)),
        "median_steps_back": float(np.median(back)),
        "median_matched_m": float(np.median(metres)) if metres else None,
    }
