"""A geodesic distance field on a coarse window of the occupancy map, and its grid helpers.

:class:`DistanceField` holds what :class:`t2nav.navigation.planner.Planner` solves: metres to
the nearest target per coarse planning cell (``plan_factor`` fine map cells on a side) inside
a window of the map, plus the blocked cells and the cost grid it was solved on. Coordinates
follow :mod:`t2nav.core.frames` (``row`` with episode y, ``col`` with episode x, the episode
origin at the centre cell of the fine map).

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DistanceField", "disk", "nearest_open"]


class DistanceField:
    """A geodesic distance field (metres) on a coarse window of the map.

    Attributes
    ----------
    dist : (h, w) float, metres to the nearest target; ``inf`` where unreachable/blocked
    blocked : (h, w) bool, blocked coarse cells
    cost : (h, w) float, the cost grid the field was solved on (``inf`` where blocked)
    r0, c0 : int, fine-map (row, col) of the window's top-left corner
    factor : int, fine cells per coarse cell
    cell_m : float, fine cell size, metres
    n : int, side of the fine map in cells

    Introduced in notebook 05.
    """

    def __init__(self, dist, blocked, cost, r0, c0, factor, cell_m, n):
        self.dist = dist
        self.blocked = blocked
        self.cost = cost
        self.r0, self.c0, self.factor, self.cell_m, self.n = r0, c0, factor, cell_m, n

    def coarse(self, xy) -> tuple[int, int]:
        """Episode (x, y) to the coarse (row, col), possibly outside the window."""
        c = self.n // 2
        col = int(math.floor(float(xy[0]) / self.cell_m)) + c
        row = int(math.floor(float(xy[1]) / self.cell_m)) + c
        return (row - self.r0) // self.factor, (col - self.c0) // self.factor

    def xy(self, r: int, c: int) -> np.ndarray:
        """Coarse cell centre to episode (x, y) metres."""
        k = self.n // 2
        fr = self.r0 + (r + 0.5) * self.factor
        fc = self.c0 + (c + 0.5) * self.factor
        return np.array([(fc - k) * self.cell_m, (fr - k) * self.cell_m])

    def inside(self, r: int, c: int) -> bool:
        return 0 <= r < self.dist.shape[0] and 0 <= c < self.dist.shape[1]

    def at(self, xy) -> float:
        """Field value (metres) at episode (x, y); ``inf`` outside the window."""
        r, c = self.coarse(xy)
        return float(self.dist[r, c]) if self.inside(r, c) else math.inf

    def at_many(self, xy: np.ndarray) -> np.ndarray:
        """(n,) field values (metres) at (n, 2) episode (x, y): :meth:`at` of each point."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        k = self.n // 2
        col = np.floor(xy[:, 0] / self.cell_m).astype(np.int64) + k
        row = np.floor(xy[:, 1] / self.cell_m).astype(np.int64) + k
        r, c = (row - self.r0) // self.factor, (col - self.c0) // self.factor
        h, w = self.dist.shape
        ok = (r >= 0) & (r < h) & (c >= 0) & (c < w)
        out = np.full(len(xy), math.inf)
        out[ok] = self.dist[r[ok], c[ok]]
        return out


def disk(k: int) -> np.ndarray:
    """Boolean disc (2k + 1, 2k + 1) of radius ``k`` cells (a dilation structure).

    Introduced in notebook 05.
    """
    yy, xx = np.mgrid[-k : k + 1, -k : k + 1]
    return (yy**2 + xx**2) <= k * k + 0.5


def nearest_open(blocked: np.ndarray, r: int, c: int):
    """Nearest unblocked cell to (r, c) of ``blocked`` (h, w) bool, by Euclidean distance.

    Ties are broken by raster order; ``(None, None)`` when every cell is blocked.
    Introduced in notebook 05.
    """
    open_r, open_c = np.nonzero(~blocked)
    if len(open_r) == 0:
        return None, None
    d2 = (open_r - r) ** 2 + (open_c - c) ** 2
    i = int(np.argmin(d2))
    return int(open_r[i]), int(open_c[i])
