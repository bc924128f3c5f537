"""Obstacle dilations kept up to date between replans, and the planner's max-pooling.

The planner blocks obstacles dilated by the agent radius and makes cells near obstacles
dearer (:meth:`t2nav.navigation.planner.Planner.cost_grid`). Solving a new field used to
dilate the whole explored window each time, although a step adds only a few obstacle cells.
:class:`ObstacleDilation` keeps the dilation of the whole map and, when the map changed,
dilates only a window around the cells that became obstacles (a dilation is the union of
the discs around each obstacle cell, so OR-ing that window's dilation into the kept one is
exact); obstacles that disappeared (a map written by hand) make it start again.

Its window equals what dilating the window alone gives when no obstacle lies outside the
window within the disc's radius (obstacles lie in the explored area, the window is the
explored box plus a margin); otherwise :meth:`ObstacleDilation.window` dilates the window
alone, as before, so the result is the same in every case.

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

__all__ = ["ObstacleDilation", "pool_any"]


def pool_any(a: np.ndarray, f: int) -> np.ndarray:
    """(h // f, w // f) bool: whether any of each f x f block of ``a`` (h, w) is True.

    ``h`` and ``w`` must be multiples of ``f``. Introduced in notebook 05.
    """
    h, w = a.shape
    if h % f or w % f:
        raise ValueError(f"pool_any: shape {a.shape} is not a multiple of f = {f}")
    out = a[0::f, 0::f].copy()
    for i in range(f):
        for j in range(f):
            if i or j:
                out |= a[i::f, j::f]
    return out


class ObstacleDilation:
    """Dilations of an occupancy map's obstacles by fixed structures, updated incrementally.

    Parameters
    ----------
    structures : sequence of (2k + 1, 2k + 1) bool arrays, the dilation structures (centred)

    Introduced in notebook 05.
    """

    def __init__(self, structures) -> None:
        self.structures = [np.asarray(s, dtype=bool) for s in structures]
        for s in self.structures:
            if s.ndim != 2 or s.shape[0] != s.shape[1] or s.shape[0] % 2 == 0:
                raise ValueError(f"ObstacleDilation: structure shape {s.shape} is not odd square")
        self.k = max(s.shape[0] // 2 for s in self.structures)
        self._occ = None
        self._seen: np.ndarray | None = None  # the obstacles the dilations hold
        self._dil: list[np.ndarray] = []

    def _refresh(self, occ) -> None:
        obs = occ.obstacle
        if self._occ is not occ or self._seen is None or self._seen.shape != obs.shape:
            self._occ = occ
            self._seen = np.zeros_like(obs)
            self._dil = [np.zeros_like(obs) for _ in self.structures]
        changed = obs != self._seen
        if not changed.any():
            return
        if (changed & self._seen).any():  # an obstacle disappeared: start again
            self._dil = [ndimage.binary_dilation(obs, structure=s) for s in self.structures]
            self._seen = obs.copy()
            return
        rows = np.flatnonzero(changed.any(axis=1))
        cols = np.flatnonzero(changed.any(axis=0))
        k, n_r, n_c = self.k, obs.shape[0], obs.shape[1]
        r0, r1 = max(rows[0] - 2 * k, 0), min(rows[-1] + 2 * k + 1, n_r)
        c0, c1 = max(cols[0] - 2 * k, 0), min(cols[-1] + 2 * k + 1, n_c)
        sub = obs[r0:r1, c0:c1]
        for s, dil in zip(self.structures, self._dil):
            dil[r0:r1, c0:c1] |= ndimage.binary_dilation(sub, structure=s)
        self._seen = obs.copy()

    def window(self, occ, rs: slice, cs: slice) -> list[np.ndarray]:
        """Per structure, the dilation of ``occ.obstacle[rs, cs]`` alone (zero outside)."""
        obs = occ.obstacle
        win = obs[rs, cs]
        if not win.any():
            return [win.copy() for _ in self.structures]
        k = self.k
        ring = obs[max(rs.start - k, 0) : rs.stop + k, max(cs.start - k, 0) : cs.stop + k]
        if int(np.count_nonzero(ring)) != int(np.count_nonzero(win)):
            return [ndimage.binary_dilation(win, structure=s) for s in self.structures]
        self._refresh(occ)
        return [d[rs, cs].copy() for d in self._dil]
