"""Instance-image-navigation metrics: success, SPL and distance to goal at three thresholds.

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
- Three thresholds, the success distances the field uses (:data:`SUCCESS_DISTANCES_M`):
  1.0 m (the paper's and UniGoal's protocol), 0.2 m (habitat-lab's default ``Success``
  measure, used by IEVE) and 0.1 m (habitat-lab's InstanceImageNav benchmark, used by
  Mod-IIN). Metric names are the result line's field names
  (:data:`t2nav.evaluation.runs.lines.FIELDS`): ``success_1m``, ``spl_0p2m``, ``spl_0p1m``
  (:func:`metric_key`), ``d0_m``, ``distance_to_goal_m``, ``path_length_m``.
- :func:`record_metrics` is the one place where an episode's metrics are computed from the
  world (``t2nav run``, the runner, notebook 05 all call it).
- ``d0 = 0`` (start already at a view point) gives SPL = success (the 0/0 limit), not NaN.
- Aggregates are plain means over episodes with the standard error of the mean beside them
  (``..._sem``); a failed or unfinished episode counts as a failure.

Introduced in notebook 06.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from t2nav.core.contracts import World
from t2nav.core.record import EpisodeRecord

__all__ = [
    "SUCCESS_DISTANCES_M",
    "SUCCESS_DISTANCE_USERS",
    "episode_metrics",
    "metric_key",
    "path_length",
    "record_metrics",
    "spl",
    "success",
    "summarize",
]

#: Success thresholds in metres: the paper's (UniGoal's) 1.0 m first, then habitat-lab's
#: default 0.2 m (IEVE) and its InstanceImageNav benchmark's 0.1 m (Mod-IIN).
SUCCESS_DISTANCES_M: tuple[float, ...] = (1.0, 0.2, 0.1)

#: Which methods report at each success distance (metres -> names), for table notes.
SUCCESS_DISTANCE_USERS: dict[float, str] = {
    1.0: "the paper, UniGoal",
    0.2: "habitat-lab's default Success, IEVE",
    0.1: "habitat-lab's InstanceImageNav benchmark, Mod-IIN",
}


def metric_key(name: str, success_distance_m: float) -> str:
    """``"success_1m"``, ``"spl_0p1m"``: the name of a thresholded metric (a result-line field).

    The threshold is written with ``%g`` and the decimal point as ``p``.

    Introduced in notebook 06.
    """
    return f"{name}_{float(success_distance_m):g}m".replace(".", "p")


def path_length(positions) -> float:
    """Sum of distances (m) between consecutive positions (T, 2) or (T, 3); 0 if T < 2.

    Introduced in notebook 06.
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
    """1.0 if STOP was called strictly within ``success_distance_m`` of the goal, else 0.0.

    Introduced in notebook 06.
    """
    if not success_distance_m > 0:
        raise ValueError(f"success_distance_m must be > 0, got {success_distance_m!r}")
    d = float(distance_to_goal_m)
    return float(bool(stop_called) and math.isfinite(d) and d < success_distance_m)


def spl(success_value: float, start_distance_m: float, path_length_m: float) -> float:
    """Success weighted by path length, ``S * d0 / max(d0, p)`` (standard, not the paper's).

    Introduced in notebook 06.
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
) -> dict[str, Any]:
    """All metrics of one finished episode, named and typed as in a result line.

    Parameters
    ----------
    positions : (T + 1, 3) or (T + 1, 2) agent positions in metres, start first.
    stop_called : the agent ended the episode with STOP (not by the step budget).
    distance_to_goal_m : final geodesic distance to the nearest view point, metres.
    start_distance_m : geodesic start distance ``d0`` (``info.geodesic_distance``), metres.
    success_distances_m : thresholds in metres.

    Returns
    -------
    dict with ``distance_to_goal_m``, ``path_length_m``, ``d0_m`` (floats, metres),
    ``stop_called`` (bool), ``steps`` (int, T) and, for every threshold ``s``,
    ``success_{s}m`` (bool) and ``spl_{s}m`` (float in [0, 1]) (:func:`metric_key`).

    Introduced in notebook 06.
    """
    p = path_length(positions)
    out: dict[str, Any] = {
        "distance_to_goal_m": float(distance_to_goal_m),
        "path_length_m": p,
        "d0_m": float(start_distance_m),
        "stop_called": bool(stop_called),
        "steps": max(len(np.asarray(positions)) - 1, 0),
    }
    for s in success_distances_m:
        ok = success(stop_called, distance_to_goal_m, s)
        out[metric_key("success", s)] = bool(ok)
        out[metric_key("spl", s)] = spl(ok, start_distance_m, p)
    return out


def record_metrics(
    world: World,
    record: EpisodeRecord,
    success_distances_m: Sequence[float] = SUCCESS_DISTANCES_M,
) -> dict[str, Any]:
    """:func:`episode_metrics` of a finished episode, distances measured by the world.

    ``d0`` is the world's geodesic distance from the first recorded position, the final
    distance from the last one; success needs STOP as the last action.

    Parameters
    ----------
    world : the World the episode ran in, still (or again) on that episode
    record : the episode's :class:`t2nav.core.record.EpisodeRecord`
    success_distances_m : thresholds in metres

    Introduced in notebook 05.
    """
    positions = record.positions
    d0 = float(world.geodesic_distance_to_goal(positions[0]))
    dist = float(world.geodesic_distance_to_goal(positions[-1]))
    return episode_metrics(positions, record.stopped, dist, d0, success_distances_m)


def summarize(rows: Iterable[Mapping[str, float]]) -> dict[str, float]:
    """Mean and standard error of each metric over episodes; ``episodes`` = their count.

    Introduced in notebook 06.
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
