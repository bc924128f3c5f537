"""What the loop responses leave for the frontier choice, read by every explorer.

A loop response (:mod:`t2nav.navigation.loop_responses`) writes into one :class:`LoopMemory`
per episode; the explorer (:mod:`t2nav.navigation.exploration`, :mod:`t2nav.navigation.unigoal`)
reads it when it scores frontiers, so each response works with each explorer:

- **blacklist** (:class:`~t2nav.mapping.frontiers.Blacklist`): disc regions, flagged on the
  frontier (the kit subtracts ``w_black`` = 3 from its score, 18 m of path at its
  ``dist_ref_m`` of 6 m; UniGoal's score subtracts the same 18 m, :data:`BLACKLIST_COST_M`).
- **visited locations**: a frontier pays ``cost_m`` metres of path for each location whose disc
  its planned path crosses (:func:`path_crossings`).
- **cycles**: a frontier pays ``cost_m * max(0, 1 - |x - c| / R)`` metres, ``c`` the cycle's
  centroid and ``R`` its extent plus a margin, until a step deadline.
- **damped discs**: a frontier inside one has its score multiplied by ``factor`` (divided, when
  the score is negative, so that it still gets worse), until a step deadline.

Each explorer states its score per metre of path (the kit 1 / 6, UniGoal 1), so that costs in
metres mean the same to both.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from t2nav.mapping.frontiers import Blacklist

__all__ = ["BLACKLIST_COST_M", "LoopContext", "LoopMemory", "field_at", "path_crossings"]

#: A blacklisted frontier's cost in metres of path outside the kit's score: the kit's
#: ``w_black`` (3) at its ``dist_ref_m`` (6 m).
BLACKLIST_COST_M = 18.0


@dataclass(frozen=True)
class LoopContext:
    """One loop detection as a response sees it.

    Attributes
    ----------
    step : int, the step of the detection
    matched_xy : (2,) float, episode-frame position of the matched earlier place, metres
    matched_step : int or None, step of the matched place
    confidence : float, the detection's confidence (the loops oracle's is 1.0)
    pose_xy : (2,) float, the agent's position at the detection, metres
    cycle_xy : (k, 2) float, the agent's positions from ``matched_step`` to now, metres

    Introduced in notebook 05.
    """

    step: int
    matched_xy: np.ndarray
    matched_step: int | None
    confidence: float
    pose_xy: np.ndarray
    cycle_xy: np.ndarray

    @classmethod
    def of(cls, step, matched_xy, confidence, matched_step, pose, trail) -> LoopContext:
        """The context of a detection at ``step``: ``pose`` (3,) or None (the last of
        ``trail``, the agent's (2,) positions by step), the cycle from ``matched_step`` on;
        ``confidence`` None counts as 1.0. Introduced in notebook 05."""
        here = trail[-1] if pose is None and trail else pose
        here = np.asarray(matched_xy if here is None else here, dtype=float)[:2]
        first = len(trail) if matched_step is None else max(int(matched_step), 0)
        cycle = np.array(list(trail[first:]) + [here]).reshape(-1, 2)
        conf = 1.0 if confidence is None else float(confidence)
        matched = np.asarray(matched_xy, dtype=float)[:2]
        return cls(int(step), matched, matched_step, conf, here, cycle)


def field_at(field, xy: np.ndarray) -> np.ndarray:
    """Field values (metres) at episode points ``xy`` (n, 2); ``inf`` outside the window.

    Vectorised :meth:`t2nav.navigation.distance_field.DistanceField.at`.
    Introduced in notebook 05.
    """
    rr, cc = _coarse(field, xy)
    h, w = field.dist.shape
    inside = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
    out = np.full(len(rr), np.inf)
    out[inside] = field.dist[rr[inside], cc[inside]]
    return out


def _coarse(field, xy) -> tuple[np.ndarray, np.ndarray]:
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    k = field.n // 2
    col = np.floor(xy[:, 0] / field.cell_m).astype(np.int64) + k
    row = np.floor(xy[:, 1] / field.cell_m).astype(np.int64) + k
    return (row - field.r0) // field.factor, (col - field.c0) // field.factor


def _parents(dist: np.ndarray) -> np.ndarray:
    """Flat index of each cell's lowest 8-neighbour on the field (itself at a source or off
    the field): the shortest-path tree back to the agent. Ties: first in raster order."""
    h, w = dist.shape
    pad = np.pad(dist, 1, constant_values=np.inf)
    idx = np.arange(h * w).reshape(h, w)
    pidx = np.pad(idx, 1, constant_values=-1)
    best_v = dist.copy()
    best_i = idx.copy()
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if dr == 0 and dc == 0:
                continue
            v = pad[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
            better = v < best_v
            best_v = np.where(better, v, best_v)
            best_i = np.where(better, pidx[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w], best_i)
    best_i[~np.isfinite(dist)] = idx[~np.isfinite(dist)]
    return best_i.ravel()


def path_crossings(field, centres_xy: np.ndarray, radius_m: float) -> np.ndarray:
    """How many of the discs ``centres_xy`` (m, 2) of ``radius_m`` (m) the shortest path from
    the agent (the field's source) to each coarse cell crosses.

    The path is the descent of the field (each cell to its lowest neighbour, which ends at the
    agent); a disc is crossed when a cell of the path, the end cell included, has its centre
    within ``radius_m`` of the disc's centre.

    Returns
    -------
    (h, w) int, the field's shape; 0 where the field is infinite

    Introduced in notebook 05.
    """
    dist = field.dist
    h, w = dist.shape
    out = np.zeros(h * w, dtype=np.int64)
    centres = np.asarray(centres_xy, dtype=np.float64).reshape(-1, 2)
    if not len(centres):
        return out.reshape(h, w)
    parent = _parents(dist)
    k = field.n // 2
    rr, cc = np.mgrid[0:h, 0:w]
    x = ((field.c0 + (cc + 0.5) * field.factor) - k) * field.cell_m
    y = ((field.r0 + (rr + 0.5) * field.factor) - k) * field.cell_m
    jumps = max(int(math.ceil(math.log2(max(h * w, 2)))) + 1, 1)
    for cx, cy in centres:
        crossed = (np.hypot(x - cx, y - cy) <= radius_m).ravel()
        p = parent.copy()
        for _ in range(jumps):
            crossed = crossed | crossed[p]
            p = p[p]
        out += crossed
    out[~np.isfinite(dist).ravel()] = 0
    return out.reshape(h, w)


class LoopMemory:
    """What the loop responses of one episode left for the frontier choice.

    Attributes
    ----------
    blacklist : Blacklist, disc regions excluded until a step deadline
    visited : list of ((2,) float, radius_m, cost_m), loop locations kept for the episode
    cycles : list of ((2,) centroid, extent R m, cost_m, until step)
    damped : list of ((2,) centre, radius_m, factor, until step)

    Introduced in notebook 05.
    """

    def __init__(self, blacklist: Blacklist | None = None) -> None:
        self.blacklist = blacklist if blacklist is not None else Blacklist()
        self.visited: list[tuple[np.ndarray, float, float]] = []
        self.cycles: list[tuple[np.ndarray, float, float, int]] = []
        self.damped: list[tuple[np.ndarray, float, float, int]] = []

    def add_visited(self, xy, radius_m: float, cost_m: float) -> bool:
        """Keep loop location ``xy`` (2,) m; one within ``radius_m`` of a kept one is the same
        place and is not added again (False)."""
        p = np.asarray(xy, dtype=np.float64)[:2].copy()
        if any(np.hypot(*(p - c)) <= radius_m for c, _, _ in self.visited):
            return False
        self.visited.append((p, float(radius_m), float(cost_m)))
        return True

    def add_cycle(self, cycle_xy, margin_m: float, cost_m: float, until_step: int) -> None:
        """Penalise frontiers near the centroid of ``cycle_xy`` (k, 2) m until ``until_step``."""
        pts = np.asarray(cycle_xy, dtype=np.float64).reshape(-1, 2)
        c = pts.mean(axis=0)
        extent = float(np.hypot(*(pts - c).T).max()) + float(margin_m)
        self.cycles.append((c, extent, float(cost_m), int(until_step)))

    def add_damped(self, xy, radius_m: float, factor: float, until_step: int) -> None:
        """Multiply scores within ``radius_m`` of ``xy`` (2,) m by ``factor`` until then."""
        p = np.asarray(xy, dtype=np.float64)[:2].copy()
        self.damped.append((p, float(radius_m), float(factor), int(until_step)))

    def acts(self, step: int) -> bool:
        """Whether anything but the blacklist changes a score at ``step``."""
        self.cycles = [c for c in self.cycles if c[3] > step]
        self.damped = [d for d in self.damped if d[3] > step]
        return bool(self.visited or self.cycles or self.damped)

    def cost_m(self, cells_xy: np.ndarray, field, step: int) -> np.ndarray:
        """(n,) metres of path added to the frontiers ``cells_xy`` (n, 2) m at ``step``
        (``field``: the explorer's distance field from the agent)."""
        cells = np.asarray(cells_xy, dtype=np.float64).reshape(-1, 2)
        cost = np.zeros(len(cells))
        for centre, radius, per in self.visited:
            cross = path_crossings(field, centre[None, :], radius)
            rr, cc = _coarse(field, cells)
            h, w = cross.shape
            ok = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
            n = np.zeros(len(cells))
            n[ok] = cross[rr[ok], cc[ok]]
            near = np.hypot(*(cells - centre).T) <= radius  # the end cell is on the path
            cost += per * np.maximum(n, near)
        for c, extent, per, until in self.cycles:
            if until > step:
                cost += per * np.maximum(0.0, 1.0 - np.hypot(*(cells - c).T) / extent)
        return cost

    def factor(self, cells_xy: np.ndarray, step: int) -> np.ndarray:
        """(n,) score multipliers of the frontiers ``cells_xy`` (n, 2) m at ``step``."""
        cells = np.asarray(cells_xy, dtype=np.float64).reshape(-1, 2)
        out = np.ones(len(cells))
        for centre, radius, f, until in self.damped:
            if until > step:
                out = np.where(np.hypot(*(cells - centre).T) <= radius, out * f, out)
        return out

    def adjust(self, scores, cells_xy, field, step: int, per_m: float) -> np.ndarray:
        """``scores`` (n,) of the frontiers ``cells_xy`` (n, 2) m with the costs and factors
        applied: ``s - per_m * cost_m``, then times the factor (divided by it where the
        score is negative). ``per_m``: the explorer's score per metre of path.

        Introduced in notebook 05.
        """
        s = np.asarray(scores, dtype=np.float64) - per_m * self.cost_m(cells_xy, field, step)
        f = self.factor(cells_xy, step)
        return np.where(s >= 0, s * f, s / f)
