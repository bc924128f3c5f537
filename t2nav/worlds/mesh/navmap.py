"""Navigability, clearance and motion from a triangle mesh (no navmesh, no habitat-sim).

The free-space map of one floor level ``floor_y`` (the episode's start height) is built
from the visual mesh's triangles:

1. Points are sampled on every triangle (a barycentric lattice, spacing <= 0.7 cells) and
   dropped on a top-down grid of ``cell_m`` (row along z, col along x, as
   :class:`t2nav.worlds.geodesic.GeodesicMap`).
2. *Floor* cells get a sample from an upward-facing triangle (normal y > 0.7) within
   ``step_height_m`` of ``floor_y``; *obstacle* cells get any sample in the agent's height
   band ``(floor_y + step_height_m, floor_y + agent_height_m]`` (walls, furniture, table
   tops; lintels above doors and ceilings are higher, low clutter is stepped over).
3. Clearance (m) = distance from a point to the nearest obstacle or non-floor cell: the
   Euclidean distance transform between cell centres minus half a cell, read bilinearly.
   Being a raster, it can be short of the true distance by up to one cell; a position is
   navigable when ``clearance >= agent_radius_m - cell_m`` (the tolerance), so positions the
   exact geometry accepts are accepted here.

Motion (the counterpart of habitat's navmesh ``try_step``) moves the agent disk along the
step while it stays navigable: the embedded houses' own path check,
:func:`t2nav.worlds.motion.advance`, on :meth:`NavMap.navigable` as the free-space
predicate (the whole path sampled, so it never tunnels through a wall). When blocked with
sliding on, the rest of the move is tried along the wall tangent (perpendicular to the
clearance gradient at the contact) and along the two axes, and the end point closest to the
intended target is kept, as the navmesh returns the navigable point nearest to the target.
(MiniHouseWorld's walls are all axis-aligned, so it tries the axes only.)

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from t2nav.worlds.config import WorldConfig
from t2nav.worlds.motion import advance

__all__ = ["NAV_CELL_M", "STEP_HEIGHT_M", "NavMap"]

#: Obstacles lower than this (m) above the floor are stepped over (thresholds, rugs).
STEP_HEIGHT_M = 0.10
#: Raster cell (m) of the free-space map: the navigability tolerance.
NAV_CELL_M = 0.02


def _sample_points(tris: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Points (n, 3) on the triangles (F, 3, 3) and the index (n,) of their triangle."""
    edges = np.linalg.norm(tris[:, [1, 2, 0]] - tris, axis=2).max(axis=1)
    k = np.clip(np.ceil(edges / spacing), 1, 2000).astype(int)
    pts, idx = [], []
    for kk in np.unique(k):
        sel = np.nonzero(k == kk)[0]
        i, j = np.meshgrid(np.arange(kk + 1), np.arange(kk + 1), indexing="ij")
        keep = i + j <= kk
        a, b = i[keep] / kk, j[keep] / kk
        w = np.stack([1.0 - a - b, a, b], axis=1)  # (m, 3) barycentric weights
        for s in range(0, len(sel), max(1, 2_000_000 // len(w))):
            t = tris[sel[s : s + max(1, 2_000_000 // len(w))]]
            p = np.einsum("mk,fkd->fmd", w, t)
            pts.append(p.reshape(-1, 3))
            idx.append(np.repeat(sel[s : s + len(t)], len(w)))
    return np.concatenate(pts), np.concatenate(idx)


class NavMap:
    """Free space of one floor of a mesh and the agent's motion on it.

    Parameters
    ----------
    tris : (F, 3, 3) float triangles in metres (y up)
    floor_y : float, floor height (m) of this level
    agent_radius_m, agent_height_m : the agent's disk and height
    step_height_m : obstacles lower than this above the floor are stepped over
    cell_m : raster cell (m)

    Introduced in notebook 05.
    """

    def __init__(
        self,
        tris,
        floor_y: float,
        agent_radius_m: float = WorldConfig.agent_radius_m,
        agent_height_m: float = WorldConfig.agent_height_m,
        step_height_m: float = STEP_HEIGHT_M,
        cell_m: float = NAV_CELL_M,
    ) -> None:
        tris = np.asarray(tris, dtype=np.float64)
        self.floor_y, self.cell_m = float(floor_y), float(cell_m)
        self.radius_m, self.tol_m = float(agent_radius_m), float(cell_m)
        lo, hi = floor_y - step_height_m, floor_y + agent_height_m
        ys = tris[..., 1]
        tris = tris[(ys.max(axis=1) >= lo) & (ys.min(axis=1) <= hi)]
        if not len(tris):
            raise ValueError(f"mesh has no triangle near floor height y = {floor_y:.3f} m")
        n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        up = n[:, 1] / np.maximum(np.linalg.norm(n, axis=1), 1e-12) > 0.7
        pts, idx = _sample_points(tris, 0.7 * cell_m)
        y = pts[:, 1]
        is_floor = up[idx] & (np.abs(y - floor_y) <= step_height_m)
        is_obst = (y > floor_y + step_height_m) & (y <= hi)
        xz = pts[:, [0, 2]]
        fxz = xz[is_floor]
        if not len(fxz):
            raise ValueError(f"mesh has no floor at height y = {floor_y:.3f} m")
        self.origin_xz = fxz.min(axis=0) - 2 * cell_m
        h, w = (np.ceil((fxz.max(axis=0) + 2 * cell_m - self.origin_xz) / cell_m)[::-1]).astype(int)
        occ = np.ones((h, w), dtype=bool)
        for sel, val in ((is_floor, False), (is_obst, True)):
            rc = np.floor((xz[sel] - self.origin_xz) / cell_m).astype(int)[:, ::-1]
            ok = (rc[:, 0] >= 0) & (rc[:, 0] < h) & (rc[:, 1] >= 0) & (rc[:, 1] < w)
            occ[rc[ok, 0], rc[ok, 1]] = val
        self.occupied = occ
        self.clear_m = np.maximum(ndimage.distance_transform_edt(~occ) * cell_m - 0.5 * cell_m, 0)

    def clearance(self, xz) -> np.ndarray:
        """Clearance (m) at points (..., 2) (x, z): bilinear in the raster, 0 outside it.

        Introduced in notebook 05.
        """
        xz = np.asarray(xz, dtype=float)
        g = (xz - self.origin_xz) / self.cell_m - 0.5
        flat = g.reshape(-1, 2)
        out = ndimage.map_coordinates(
            self.clear_m, [flat[:, 1], flat[:, 0]], order=1, mode="constant", cval=0.0
        )
        return out.reshape(xz.shape[:-1])

    def navigable(self, xz) -> np.ndarray:
        """Bool (...): the agent disk fits at the points (x, z) (within the raster tolerance)."""
        return self.clearance(xz) >= self.radius_m - self.tol_m

    def free_grid(self, cell_m: float) -> tuple[np.ndarray, np.ndarray, float]:
        """``(free (H, W) bool, origin_xz (2,), cell_m)`` on a coarser grid, for geodesics."""
        x0, z0 = self.origin_xz
        h, w = self.clear_m.shape
        nw, nh = int(w * self.cell_m / cell_m), int(h * self.cell_m / cell_m)
        xs, zs = x0 + (np.arange(nw) + 0.5) * cell_m, z0 + (np.arange(nh) + 0.5) * cell_m
        free = self.navigable(np.stack(np.meshgrid(xs, zs), axis=-1))
        return free, self.origin_xz.copy(), float(cell_m)

    # --- motion ------------------------------------------------------------------------
    def _normal(self, p: np.ndarray) -> np.ndarray:
        e = self.cell_m
        g = np.array(
            [
                self.clearance(p + [e, 0]) - self.clearance(p - [e, 0]),
                self.clearance(p + [0, e]) - self.clearance(p - [0, e]),
            ]
        )
        n = float(np.linalg.norm(g))
        return g / n if n > 1e-12 else np.zeros(2)

    def move(self, p, d, allow_sliding: bool = True) -> tuple[np.ndarray, bool]:
        """End point (2,) of moving the agent from ``p`` by ``d`` (x, z) and whether it collided."""
        p, d = np.asarray(p, dtype=float), np.asarray(d, dtype=float)
        t = advance(self.navigable, p, d)
        if t == 1.0:
            return p + d, False
        q = p + t * d
        if not allow_sliding:
            return q, True
        target, rest = p + d, (1.0 - t) * d
        n = self._normal(q)
        cands = [rest - min(0.0, float(rest @ n)) * n, rest * [1, 0], rest * [0, 1]]
        best = q
        for c in cands:
            if float(np.abs(c).sum()) > 1e-9:
                end = q + advance(self.navigable, q, c) * c
                if np.linalg.norm(end - target) < np.linalg.norm(best - target) - 1e-12:
                    best = end
        return best, True

    def __repr__(self) -> str:
        h, w = self.occupied.shape
        free = float(np.mean(self.clear_m >= self.radius_m)) * h * w * self.cell_m**2
        return (
            f"NavMap({w}x{h} cells of {self.cell_m} m, floor y={self.floor_y}, {free:.1f} m^2 free)"
        )
