"""Geodesic distances on a fine occupancy grid of a house (scikit-image minimum-cost paths).

A :class:`GeodesicMap` wraps a boolean grid of navigable cells (free space already eroded by
the agent radius, from :meth:`t2nav.worlds.scene.SceneSpec.free_space`) and answers the
questions episodes and metrics ask: is a point navigable, which free cell is nearest, and how
far is the shortest path from a point to a set of targets (the goal's view points).

Grid convention (shared with ``scene.py``): ``free[row, col]``, row along z, col along x; the
centre of cell (row, col) is ``origin_xz + (col + 0.5, row + 0.5) * cell_m`` as (x, z).

Choices
-------
- Solver: scipy's Dijkstra (``scipy.sparse.csgraph.dijkstra`` with ``min_only=True`` over all
  targets at once) on the grid graph, edge length = step length in metres. scikit-fmm, which
  the baselines use, builds from source and is not installable on every machine; scikit-image's
  ``MCP_Geometric`` is limited to unit offsets (8-connected), whose open-space paths are up to
  8.2% too long (at 22.5 deg).
- Neighbourhood: 16 (the 8 king moves plus the 8 knight moves). The worst open-space error is
  then 2.7% (near 14.0 and 36.9 deg, see ``tests/test_worlds_geodesic.py``); habitat-sim's navmesh
  gives exact any-angle paths, so the small bias keeps SPL's start distance comparable.
- No corner cutting: a diagonal move needs both orthogonal neighbours free, a knight move the
  two cells it passes over, so a path never crosses a blocked cell, even at a corner.
- Off-grid or blocked query points are snapped to the nearest free cell and the straight
  distance to that cell's centre is added (agents rest on cell boundaries in continuous worlds).
  Points farther than ``max_snap_m`` from free space are unreachable (``inf``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from t2nav.worlds.config import WorldConfig

__all__ = ["GeodesicMap"]

# (dr, dc) moves with the cells each one passes over (that must be free too).
_MOVES = []
for _dr in (-2, -1, 0, 1, 2):
    for _dc in (-2, -1, 0, 1, 2):
        if (_dr, _dc) == (0, 0) or (abs(_dr) == 2 and abs(_dc) == 2):
            continue
        if abs(_dr) == 2 and _dc == 0 or abs(_dc) == 2 and _dr == 0:
            continue
        if abs(_dr) == 1 and abs(_dc) == 1:
            over = [(_dr, 0), (0, _dc)]
        elif abs(_dr) == 2:
            over = [(_dr // 2, 0), (_dr // 2, _dc)]
        elif abs(_dc) == 2:
            over = [(0, _dc // 2), (_dr, _dc // 2)]
        else:
            over = []
        _MOVES.append(((_dr, _dc), over))


class GeodesicMap:
    """Navigability and geodesic fields on a grid of free cells.

    Parameters
    ----------
    free : (H, W) bool, True where the agent's centre may be (already eroded by its radius).
    origin_xz : (2,) float, world (x, z) in metres of the grid's corner (row 0, col 0).
    cell_m : float, cell size in metres.
    max_snap_m : float, farthest a query point may lie from free space and still be snapped.

    Introduced in notebook 05.
    """

    def __init__(self, free, origin_xz, cell_m: float, max_snap_m: float = 0.5) -> None:
        free = np.asarray(free)
        if free.ndim != 2 or free.dtype != bool:
            raise ValueError(f"free must be a 2-D bool array, got {free.dtype} {free.shape}")
        origin = np.asarray(origin_xz, dtype=float).reshape(-1)
        if origin.shape != (2,) or not np.all(np.isfinite(origin)):
            raise ValueError(f"origin_xz must be 2 finite numbers, got {origin_xz!r}")
        if not float(cell_m) > 0.0:
            raise ValueError(f"cell_m must be > 0, got {cell_m!r}")
        if not free.any():
            raise ValueError("free has no navigable cell")
        self.free = free
        self.origin_xz = origin
        self.cell_m = float(cell_m)
        self.max_snap_m = float(max_snap_m)
        self._graph = None
        self._nearest = None

    @classmethod
    def from_scene(
        cls,
        spec,
        cell_m: float = WorldConfig.geodesic_cell_m,
        agent_radius_m: float = WorldConfig.agent_radius_m,
    ) -> GeodesicMap:
        """Build from a scene spec's ``free_space(cell_m, agent_radius_m)``."""
        free, origin, cell = spec.free_space(cell_m=cell_m, agent_radius_m=agent_radius_m)
        return cls(free, origin, cell)

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) of the grid."""
        return self.free.shape

    # --- coordinates -------------------------------------------------------------------

    def _xz(self, xz) -> np.ndarray:
        a = np.asarray(xz, dtype=float)
        if a.shape[-1] == 3:  # [x, y, z] world positions: drop y
            a = a[..., [0, 2]]
        if a.shape[-1] != 2 or not np.all(np.isfinite(a)):
            raise ValueError(f"xz must be (..., 2) or (..., 3) finite metres, got {xz!r:.80}")
        return a

    def to_cell(self, xz) -> np.ndarray:
        """(..., 2) int (row, col) of world points (..., 2) (x, z) or (..., 3) (x, y, z)."""
        a = self._xz(xz)
        rc = np.floor((a - self.origin_xz) / self.cell_m).astype(np.intp)
        return rc[..., ::-1]

    def to_xz(self, rc) -> np.ndarray:
        """(..., 2) world (x, z) of cell centres (..., 2) (row, col)."""
        rc = np.asarray(rc, dtype=float)
        return self.origin_xz + (rc[..., ::-1] + 0.5) * self.cell_m

    def _inside(self, rc: np.ndarray) -> np.ndarray:
        h, w = self.free.shape
        return (rc[..., 0] >= 0) & (rc[..., 0] < h) & (rc[..., 1] >= 0) & (rc[..., 1] < w)

    def is_navigable(self, xz) -> bool:
        """True if the point (x, z) or (x, y, z) lies in a free cell."""
        rc = self.to_cell(xz)
        return bool(self._inside(rc) and self.free[rc[0], rc[1]])

    def _snap_cell(self, xz) -> tuple[np.ndarray, float] | None:
        """Nearest free cell of one point and the straight distance to its centre."""
        a = self._xz(xz)
        rc = self.to_cell(a)
        if self._inside(rc) and self.free[rc[0], rc[1]]:
            return rc, 0.0
        if self._nearest is None:
            _, idx = ndimage.distance_transform_edt(~self.free, return_indices=True)
            self._nearest = idx
        h, w = self.free.shape
        clipped = np.clip(rc, 0, [h - 1, w - 1])
        near = self._nearest[:, clipped[0], clipped[1]]
        d = float(np.linalg.norm(self.to_xz(near) - a))
        if d > self.max_snap_m:
            return None
        return near.astype(np.intp), d

    def snap(self, xz) -> np.ndarray:
        """(2,) (x, z) centre of the free cell nearest to the point; ValueError if too far."""
        got = self._snap_cell(xz)
        if got is None:
            raise ValueError(
                f"xz {np.asarray(xz).tolist()} is over {self.max_snap_m} m from free space"
            )
        return self.to_xz(got[0])

    # --- fields ------------------------------------------------------------------------

    def _build_graph(self):
        free = self.free
        h, w = free.shape
        index = np.arange(h * w).reshape(h, w)
        rows, cols, lens = [], [], []
        for (dr, dc), over in _MOVES:
            # source cells (r, c) with r + dr, c + dc inside the grid
            r0, r1 = max(0, -dr), min(h, h - dr)
            c0, c1 = max(0, -dc), min(w, w - dc)
            ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
            for odr, odc in over:
                ok = ok & free[r0 + odr : r1 + odr, c0 + odc : c1 + odc]
            src = index[r0:r1, c0:c1][ok]
            rows.append(src)
            cols.append(src + dr * w + dc)
            lens.append(np.full(src.size, math.hypot(dr, dc) * self.cell_m))
        n = h * w
        graph = coo_matrix(
            (np.concatenate(lens), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
        )
        return graph.tocsr()

    def _solve(self, targets_xz, predecessors: bool = False):
        pts = self._xz(targets_xz).reshape(-1, 2)
        starts = set()
        for p in pts:
            got = self._snap_cell(p)
            if got is not None:
                starts.add(int(got[0][0]) * self.free.shape[1] + int(got[0][1]))
        if not starts:
            return None
        if self._graph is None:
            self._graph = self._build_graph()
        return dijkstra(
            self._graph,
            directed=True,
            indices=sorted(starts),
            min_only=True,
            return_predecessors=predecessors,
        )

    def field_to(self, targets_xz) -> np.ndarray:
        """Geodesic distance (H, W) float in metres from every cell to the nearest target.

        ``targets_xz`` is (n, 2) (x, z) or (n, 3) (x, y, z); targets are snapped to free
        cells. Blocked and unreachable cells hold ``inf``. Introduced in notebook 05.
        """
        out = self._solve(targets_xz)
        if out is None:
            return np.full(self.free.shape, np.inf)
        field = np.asarray(out, dtype=float).reshape(self.free.shape)
        field[~self.free] = np.inf
        return field

    def distance(self, field: np.ndarray, xz) -> float:
        """Geodesic distance in metres from the point to the targets of ``field``."""
        got = self._snap_cell(xz)
        if got is None:
            return math.inf
        rc, extra = got
        return float(field[rc[0], rc[1]]) + extra

    def distance_between(self, a_xz, b_xz) -> float:
        """Geodesic distance in metres between two points (one field solve)."""
        return self.distance(self.field_to([self._xz(b_xz)]), a_xz)

    def path(self, targets_xz, start_xz) -> np.ndarray:
        """(k, 2) world (x, z) cell centres of a shortest path from ``start_xz`` to the targets.

        Empty (0, 2) if the targets are unreachable.
        """
        start = self._snap_cell(start_xz)
        out = self._solve(targets_xz, predecessors=True) if start is not None else None
        if out is None:
            return np.zeros((0, 2))
        dist, pred, _ = out
        w = self.free.shape[1]
        node = int(start[0][0]) * w + int(start[0][1])
        if not np.isfinite(dist[node]):
            return np.zeros((0, 2))
        cells = [node]
        while pred[node] >= 0:
            node = int(pred[node])
            cells.append(node)
        rc = np.stack([np.array(cells) // w, np.array(cells) % w], axis=1)
        return self.to_xz(rc)
