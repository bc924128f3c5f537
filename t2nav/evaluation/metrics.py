"""Instance-image-navigation metrics: success, SPL and distance to goal at two thresholds.

Definitions (habitat-lab's ``Success``, ``SPL`` and ``DistanceToGoal`` measures)
------------------------------------------------------------------------------
- distance to goal: geodesic distance in metres from the agent to the *nearest view point*
  of the goal instance (habitat's ``distance_to: VIEW_POINTS``).
- success at threshold ``s``: STOP was called and the distance to goal is ``< s`` (strict).
- SPL: ``success * d0 / max(d0, p)`` with ``d0`` the geodesic start distance (to the nearest
  view point) and ``p`` the path length, the sum of straight distances between consecutive
  agent positions (collisions add nothing; turning adds nothing). The paper (Eq. 3) prints
  the ratio upside down, ``max(p, l) / l``, which exceeds 1; the kit uses the standard form.

Choices
-------
- Both thresholds are reported everywhere: 1.0 m (the paper's, UniGoal's and IEVE's protocol)
  and 0.1 m (habitat-lab's InstanceImageNav benchmark). Keys read ``success@1.0m``,
  ``spl@0.1m`` (see :func:`metric_key`).
- ``d0 = 0`` (start already at a view point) gives SPL = success (the 0/0 limit), not NaN.
- Aggregates are plain means over episodes with the standard error of the mean beside them
  (``..._sem``); a failed or unfinished episode counts as a failure.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

__all__ = [
    "SUCCESS_DISTANCES_M",
    "EpisodeTracker",
    "episode_metrics",
    "metric_key",
    "path_length",
    "spl",
    "success",
    "summarize",
]

#: Success thresholds in metres: the paper's protocol first, habitat-lab's benchmark second.
SUCCESS_DISTANCES_M: tuple[float, ...] = (1.0, 0.1)


def metric_key(name: str, success_distance_m: float) -> str:
    """``"success@1.0m"``-style key of a thresholded metric."""
    return f"{name}@{float(success_distance_m):.1f}m"


def path_length(positions) -> float:
    """Sum of distances (m) between consecutive positions (T, 2) or (T, 3); 0 if T < 2.

    Introduced in notebook 05.
    """
    p = np.asarray(positions, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"positions must be (T, 2) or (T, 3) metres, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("positions must be finite")
    if len(p) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def success(stop_called: bool, distance_to_goal_m: float, success_distance_m: float) -> float:
    """1.0 if STOP was called strictly within ``success_distance_m`` of the goal, else 0.0."""
    if not success_distance_m > 0:
        raise ValueError(f"success_distance_m must be > 0, got {success_distance_m!r}")
    d = float(distance_to_goal_m)
    return float(bool(stop_called) and math.isfinite(d) and d < success_distance_m)


def spl(success_value: float, start_distance_m: float, path_length_m: float) -> float:
    """Success weighted by path length, ``S * d0 / max(d0, p)`` (standard, not the paper's).

    Introduced in notebook 05.
    """
    d0, p = float(start_distance_m), float(path_length_m)
    if not (math.isfinite(d0) and d0 >= 0):
        raise ValueError(f"start_distance_m must be finite and >= 0, got {start_distance_m!r}")
    if not (math.isfinite(p) and p >= 0):
        raise ValueError(f"path_length_m must be finite and >= 0, got {path_length_m!r}")
    s = float(success_value)
    if s == 0.0:
        return 0.0
    denom = max(d0, p)
    return s if denom == 0.0 else s * d0 / denom


def episode_metrics(
    positions,
    stop_called: bool,
    distance_to_goal_m: float,
    start_distance_m: float,
    success_distances_m: Sequence[float] = SUCCESS_DISTANCES_M,
) -> dict[str, float]:
    """All metrics of one finished episode.

    Parameters
    ----------
    positions : (T, 3) or (T, 2) agent positions in metres, start first.
    stop_called : the agent ended the episode with STOP (not by the step budget).
    distance_to_goal_m : final geodesic distance to the nearest view point.
    start_distance_m : geodesic start distance ``d0`` (``info.geodesic_distance``).
    success_distances_m : thresholds in metres.

    Returns
    -------
    dict with ``distance_to_goal``, ``path_length``, ``start_distance``, ``stop_called``,
    ``steps`` (T - 1) and ``success@{s}m``, ``spl@{s}m`` for every threshold ``s``.

    Introduced in notebook 05.
    """
    p = path_length(positions)
    out = {
        "distance_to_goal": float(distance_to_goal_m),
        "path_length": p,
        "start_distance": float(start_distance_m),
        "stop_called": float(bool(stop_called)),
        "steps": float(max(len(np.asarray(positions)) - 1, 0)),
    }
    for s in success_distances_m:
        ok = success(stop_called, distance_to_goal_m, s)
        out[metric_key("success", s)] = ok
        out[metric_key("spl", s)] = spl(ok, start_distance_m, p)
    return out


def summarize(rows: Iterable[Mapping[str, float]]) -> dict[str, float]:
    """Mean and standard error of each metric over episodes; ``episodes`` = their count.

    Introduced in notebook 05.
    """
    rows = list(rows)
    if not rows:
        raise ValueError("rows must hold at least one episode's metrics")
    out: dict[str, float] = {"episodes": float(len(rows))}
    for key in rows[0]:
        vals = np.array([float(r[key]) for r in rows], dtype=float)
        finite = vals[np.isfinite(vals)]
        out[key] = float(finite.mean()) if finite.size else math.inf
        n = finite.size
        out[f"{key}_sem"] = float(finite.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
    return out


class EpisodeTracker:
    """Collects agent positions during an episode and returns :func:`episode_metrics`.

    >>> t = EpisodeTracker(start_distance_m=2.0)
    >>> t.add([0, 0, 0]); t.add([0.25, 0, 0])
    >>> t.finish(stop_called=True, distance_to_goal_m=0.5)["success@1.0m"]
    1.0

    Introduced in notebook 05.
    """

    def __init__(
        self, start_distance_m: float, success_distances_m: Sequence[float] = SUCCESS_DISTANCES_M
    ) -> None:
        self.start_distance_m = float(start_distance_m)
        self.success_distances_m = tuple(success_distances_m)
        self.positions: list[np.ndarray] = []

    def add(self, position) -> None:
        """Record the agent's position (3,) or (2,) in metres after a step (and at the start)."""
        self.positions.append(np.asarray(position, dtype=float).copy())

    def finish(self, stop_called: bool, distance_to_goal_m: float) -> dict[str, float]:
        """Metrics of the recorded trajectory."""
        pos = np.stack(self.positions) if self.positions else np.zeros((0, 3))
        return episode_metrics(
            pos, stop_called, distance_to_goal_m, self.start_distance_m, self.success_distances_m
        )
