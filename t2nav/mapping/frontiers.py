"""Frontiers: extraction, clustering and scoring with goal evidence and the TSLC blacklist.

A frontier cell is a free cell with an unknown 4-neighbour. Cells are grouped into
8-connected clusters; each cluster is represented by its member closest (by path length)
to the agent, which is where the agent would first see past it.

Score of a cluster (higher is better)::

    U = w_gain * min(gain / gain_ref, 1) + w_goal * evidence - dist / dist_ref_m
        - w_black * blacklisted

- ``dist``: geodesic path length from the agent (m) on the planner's field (UniGoal scores
  frontiers by FMM distance only; the kit adds the other terms for all four ablations alike).
- ``gain``: unknown cells within ``gain_radius_m`` of the representative (information gain).
- ``evidence`` in [0, 1]: goal-graph evidence near the frontier, from the matching stage
  (``exp(-d / evidence_scale_m)`` to matched context objects / weak candidates, see
  :mod:`t2nav.graphs.matching`).
- ``blacklisted``: the representative lies inside a region TSLC flagged as a revisited loop
  (:class:`Blacklist`). Only the +TSLC configurations ever fill the blacklist, so the
  baseline runs through the same code with an empty one.

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

__all__ = ["Blacklist", "Frontier", "find_frontiers", "near4", "score_frontiers"]

_FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


@dataclass
class Frontier:
    """One frontier cluster.

    Attributes
    ----------
    xy : (2,) float, episode (x, y) of the representative cell, metres
    size : int, cells in the cluster
    cells_xy : (n, 2) float, episode (x, y) of all member cells, metres
    dist_m, gain, evidence, blacklisted, score : filled by :func:`score_frontiers`

    Introduced in notebook 05.
    """

    xy: np.ndarray
    size: int
    cells_xy: np.ndarray
    dist_m: float = np.inf
    gain: float = 0.0
    evidence: float = 0.0
    blacklisted: bool = False
    score: float = -np.inf

    def to_dict(self) -> dict:
        return {
            "xy": [round(float(v), 3) for v in self.xy],
            "size": int(self.size),
            "dist_m": None if not np.isfinite(self.dist_m) else round(float(self.dist_m), 3),
            "gain": round(float(self.gain), 1),
            "evidence": round(float(self.evidence), 3),
            "blacklisted": bool(self.blacklisted),
            "score": None if not np.isfinite(self.score) else round(float(self.score), 4),
        }


class Blacklist:
    """Disc regions excluded from frontier choice until a step deadline (TSLC's response).

    Introduced in notebook 05.
    """

    def __init__(self) -> None:
        self.regions: list[tuple[np.ndarray, float, int]] = []

    def add(self, xy, radius_m: float, until_step: int) -> None:
        self.regions.append(
            (np.asarray(xy, dtype=np.float64)[:2].copy(), float(radius_m), until_step)
        )

    def active(self, step: int) -> list[tuple[np.ndarray, float, int]]:
        self.regions = [r for r in self.regions if r[2] > step]
        return list(self.regions)

    def contains(self, xy, step: int) -> bool:
        p = np.asarray(xy, dtype=np.float64)[:2]
        return any(np.hypot(*(p - c)) <= r for c, r, _ in self.active(step))

    def __len__(self) -> int:
        return len(self.regions)


def near4(a: np.ndarray) -> np.ndarray:
    """(h, w) bool: ``a`` or a 4-neighbour of it (the dilation by :data:`_FOUR`, zero border).

    Introduced in notebook 05.
    """
    out = a.copy()
    out[1:] |= a[:-1]
    out[:-1] |= a[1:]
    out[:, 1:] |= a[:, :-1]
    out[:, :-1] |= a[:, 1:]
    return out


def find_frontiers(occ, window=None, *, min_size: int) -> list[Frontier]:
    """Frontier clusters of an :class:`~t2nav.mapping.occupancy.OccupancyMap`.

    Parameters
    ----------
    occ : OccupancyMap
    window : (row slice, col slice), optional; defaults to the explored bounding box
    min_size : int, clusters with fewer cells are dropped (noise); the agent passes
        ``NavigatorConfig.frontier_min_cells``, the one default

    Returns
    -------
    list of Frontier, in a deterministic order (by first cell in raster order); ``xy`` is
    the cluster's cell nearest to its centroid until :func:`score_frontiers` moves it to the
    path-closest member.

    Introduced in notebook 05.
    """
    rs, cs = window if window is not None else occ.bbox(2)
    free = occ.free_seen[rs, cs] & ~occ.obstacle[rs, cs]
    unknown = ~occ.explored[rs, cs]
    front = free & near4(unknown)
    labels, n = ndimage.label(front, structure=np.ones((3, 3), dtype=bool))
    out: list[Frontier] = []
    if n == 0:
        return out
    rr, cc = np.nonzero(labels)
    lab = labels[rr, cc]
    order = np.argsort(lab, kind="stable")
    rr, cc, lab = rr[order], cc[order], lab[order]
    bounds = np.flatnonzero(np.diff(lab)) + 1
    for r_grp, c_grp in zip(np.split(rr, bounds), np.split(cc, bounds)):
        if len(r_grp) < min_size:
            continue
        rc = np.stack([r_grp + rs.start, c_grp + cs.start], axis=1)
        xy = occ.to_xy(rc)
        centre = xy.mean(axis=0)
        rep = xy[int(np.argmin(((xy - centre) ** 2).sum(axis=1)))]
        out.append(Frontier(xy=rep, size=len(r_grp), cells_xy=xy))
    return out


def score_frontiers(
    frontiers: list[Frontier],
    occ,
    field_from_agent,
    evidence_points: np.ndarray | None = None,
    evidence_weights: np.ndarray | None = None,
    blacklist: Blacklist | None = None,
    step: int = 0,
    w_gain: float = 1.0,
    gain_radius_m: float = 1.0,
    gain_ref: float = 400.0,
    dist_ref_m: float = 6.0,
    w_goal: float = 1.0,
    evidence_scale_m: float = 2.0,
    w_black: float = 3.0,
) -> list[Frontier]:
    """Fill each frontier's distance, gain, evidence, blacklist flag and score (in place).

    Parameters
    ----------
    frontiers : list of Frontier
    occ : OccupancyMap
    field_from_agent : DistanceField from the agent (:meth:`Planner.field_from`)
    evidence_points : (m, 2) float, episode (x, y) of goal-graph evidence, metres
    evidence_weights : (m,) float in [0, 1], weight of each evidence point
    blacklist : Blacklist, optional

    Returns
    -------
    The same list sorted by decreasing score (ties: input order).

    Introduced in notebook 05.
    """
    if not frontiers:
        return frontiers
    k = max(int(round(gain_radius_m / occ.cell_m)), 1)
    rs, cs = occ.bbox(k + 2)
    unk = (~occ.explored[rs, cs]).astype(np.float32)
    gain_map = ndimage.uniform_filter(unk, size=2 * k + 1, mode="constant") * (2 * k + 1) ** 2
    for f in frontiers:
        d = field_from_agent.at_many(f.cells_xy)
        if np.isfinite(d).any():
            j = int(np.argmin(d))
            f.xy, f.dist_m = f.cells_xy[j], float(d[j])
        else:
            f.dist_m = np.inf
        r, c = occ.to_cell(f.xy)
        rr, cc = r - rs.start, c - cs.start
        inside = 0 <= rr < gain_map.shape[0] and 0 <= cc < gain_map.shape[1]
        f.gain = float(gain_map[rr, cc]) if inside else 0.0
        if evidence_points is not None and len(evidence_points):
            dd = np.hypot(*(np.asarray(evidence_points)[:, :2] - f.xy).T)
            w = np.ones(len(dd)) if evidence_weights is None else np.asarray(evidence_weights)
            f.evidence = float(np.max(w * np.exp(-dd / evidence_scale_m)))
        f.blacklisted = bool(blacklist is not None and blacklist.contains(f.xy, step))
        f.score = (
            w_gain * min(f.gain / gain_ref, 1.0)
            + w_goal * f.evidence
            - f.dist_m / dist_ref_m
            - w_black * float(f.blacklisted)
        )
    idx = sorted(range(len(frontiers)), key=lambda i: (-frontiers[i].score, i))
    return [frontiers[i] for i in idx]
