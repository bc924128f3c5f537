"""Depth and pose to a global top-down grid of obstacle / free / unknown cells.

The map is a square of ``map_size_m`` (36 m, UniGoal's) at ``cell_m`` (5 cm) centred on the
episode origin; ``row`` follows episode y, ``col`` episode x (:mod:`t2nav.core.frames`).

Choices
-------
- **Obstacles from a height band.** A back-projected depth point is an obstacle when its
  height above the floor lies in ``[obstacle_min_m, obstacle_max_m]`` (5 cm to the agent
  height + 0.3 m): floor returns below the band are not obstacles, ceilings above it are
  ignored, so walls, furniture and low objects all block. Obstacles are sticky (the
  embedded worlds are static; collisions are marked too).
- **Free space by ray carving, not only floor points.** Per image column (every
  ``column_stride`` pixels) the free range is the horizontal distance of the nearest
  obstacle point of that column (or of the farthest floor return when the column sees no
  obstacle); the fan polygon from the camera through those ranges is marked explored and
  free. This also clears the floor strip under the camera's lower field of view, which floor
  points alone never see. The fan's cells are scikit-image's ``draw.polygon``'s, computed by
  scanlines (:mod:`t2nav.mapping.fill`).
- Depth is subsampled with ``depth_stride`` (2 px at 160 x 120) for speed; the map is exact
  enough at 5 cm cells for a 0.25 m forward step.
- A blocked MOVE_FORWARD marks the cells just in front of the agent as obstacles
  (:meth:`OccupancyMap.mark_collision`) so the planner routes around what depth missed.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np
from skimage.draw import line as draw_line

from t2nav.core.frames import camera_points, to_episode_frame
from t2nav.mapping.config import MapConfig
from t2nav.mapping.fill import polygon_window
from t2nav.worlds.config import WorldConfig

__all__ = ["OBSTACLE_HEADROOM_M", "OccupancyMap"]

#: Obstacle points reach this far above the agent's height (metres): what the agent could hit.
OBSTACLE_HEADROOM_M = 0.3
#: Segments whose cells :meth:`OccupancyMap.segment_cells` keeps (cleared when full).
SEGMENT_CACHE_SIZE = 4096


class OccupancyMap:
    """Global top-down occupancy grid built from depth and GPS + compass.

    Parameters
    ----------
    cell_m : float, metres per cell (5 cm)
    size_m : float, side of the square map in metres (36 m)
    camera_height_m : float, camera height above the floor, metres
    obstacle_min_m, obstacle_max_m : float, height band of obstacle points, metres; the
        default top is the agent height + :data:`OBSTACLE_HEADROOM_M`
    depth_max_m : float, depth returns beyond this are ignored, metres
    depth_stride, column_stride : int, pixel subsampling for points and free-space rays

    Attributes
    ----------
    obstacle : (N, N) bool, cells holding an obstacle point or a collision
    explored : (N, N) bool, cells seen (free or obstacle)
    free_seen : (N, N) bool, cells seen free at least once (``free`` removes obstacles)

    The grid defaults are :class:`~t2nav.mapping.config.MapConfig`'s, the camera and
    embodiment defaults :class:`~t2nav.worlds.config.WorldConfig`'s;
    :meth:`for_world` builds the map of a configured world.

    Introduced in notebook 05.
    """

    def __init__(
        self,
        cell_m: float = MapConfig.cell_m,
        size_m: float = MapConfig.size_m,
        camera_height_m: float = WorldConfig.camera_height_m,
        obstacle_min_m: float = 0.05,
        obstacle_max_m: float | None = None,
        depth_max_m: float = WorldConfig.depth_max_m,
        depth_stride: int = 2,
        column_stride: int = 4,
    ) -> None:
        if not cell_m > 0:
            raise ValueError(f"cell_m must be > 0, got {cell_m!r}")
        if not size_m > 4 * cell_m:
            raise ValueError(f"size_m must exceed a few cells, got {size_m!r}")
        if obstacle_max_m is None:
            obstacle_max_m = WorldConfig.agent_height_m + OBSTACLE_HEADROOM_M
        if not obstacle_max_m > obstacle_min_m:
            raise ValueError(
                f"obstacle_max_m ({obstacle_max_m}) must exceed obstacle_min_m ({obstacle_min_m})"
            )
        self.cell_m = float(cell_m)
        self.n = int(round(size_m / cell_m))
        self.camera_height_m = float(camera_height_m)
        self.obstacle_min_m = float(obstacle_min_m)
        self.obstacle_max_m = float(obstacle_max_m)
        self.depth_max_m = float(depth_max_m)
        self.depth_stride = int(depth_stride)
        self.column_stride = int(column_stride)
        self.obstacle = np.zeros((self.n, self.n), dtype=bool)
        self.explored = np.zeros((self.n, self.n), dtype=bool)
        self.free_seen = np.zeros((self.n, self.n), dtype=bool)
        self._segments: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}

    @classmethod
    def for_world(cls, world_config: WorldConfig, config: MapConfig | None = None) -> OccupancyMap:
        """The map of an agent in a world of ``world_config`` (camera height, agent height, depth
        range), with the grid of ``config`` (default :class:`~t2nav.mapping.config.MapConfig`).

        Introduced in notebook 05.
        """
        wc, cfg = world_config, config if config is not None else MapConfig()
        return cls(
            cell_m=cfg.cell_m,
            size_m=cfg.size_m,
            camera_height_m=wc.camera_height_m,
            obstacle_max_m=wc.agent_height_m + OBSTACLE_HEADROOM_M,
            depth_max_m=wc.depth_max_m,
        )

    # ---------------------------------------------------------------- coordinates
    def to_cell(self, xy) -> tuple[int, int]:
        """Episode (x, y) in metres to the (row, col) cell holding it (clipped to the map)."""
        c = self.n // 2
        col = int(math.floor(float(xy[0]) / self.cell_m)) + c
        row = int(math.floor(float(xy[1]) / self.cell_m)) + c
        return min(max(row, 0), self.n - 1), min(max(col, 0), self.n - 1)

    def to_cells(self, xy: np.ndarray) -> np.ndarray:
        """(n, 2) episode (x, y) metres to (n, 2) int (row, col), clipped to the map."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        c = self.n // 2
        rc = np.floor(xy[:, ::-1] / self.cell_m).astype(np.int64) + c
        return np.clip(rc, 0, self.n - 1)

    def to_xy(self, rc) -> np.ndarray:
        """(row, col) cell(s) to the episode (x, y) of the cell centre(s) in metres."""
        rc = np.asarray(rc, dtype=np.float64)
        c = self.n // 2
        return (rc[..., ::-1] - c + 0.5) * self.cell_m

    def segment_cells(self, xy_a, xy_b, skip_m: float) -> tuple[np.ndarray, np.ndarray]:
        """(rows, cols) int arrays of the cells on the segment a-b (scikit-image's ``line``
        between the two cells) whose centres lie farther than ``skip_m`` metres from both
        ends; ``xy_a``, ``xy_b`` are episode (x, y) metres.

        The cells depend on the grid only, not on what is mapped, so they are kept per
        segment (the scene graph asks for the same pairs of object positions step after
        step); the arrays returned are read-only.

        Introduced in notebook 05.
        """
        ax, ay, bx, by = float(xy_a[0]), float(xy_a[1]), float(xy_b[0]), float(xy_b[1])
        key = (ax, ay, bx, by, float(skip_m))
        hit = self._segments.get(key)
        if hit is not None:
            return hit
        ra, ca = self.to_cell((ax, ay))
        rb, cb = self.to_cell((bx, by))
        rr, cc = draw_line(ra, ca, rb, cb)
        xy = self.to_xy(np.stack([rr, cc], axis=1))
        da = np.hypot(*(xy - np.array([ax, ay])).T)
        db = np.hypot(*(xy - np.array([bx, by])).T)
        keep = (da > skip_m) & (db > skip_m)
        hit = (rr[keep], cc[keep])
        for a in hit:
            a.flags.writeable = False
        if len(self._segments) >= SEGMENT_CACHE_SIZE:
            self._segments.clear()
        self._segments[key] = hit
        return hit

    # ---------------------------------------------------------------- derived masks
    @property
    def free(self) -> np.ndarray:
        """(N, N) bool: explored and not an obstacle."""
        return self.free_seen & ~self.obstacle

    @property
    def unknown(self) -> np.ndarray:
        """(N, N) bool: never seen."""
        return ~self.explored

    # ---------------------------------------------------------------- updates
    def update(self, depth: np.ndarray, pose: np.ndarray, K: np.ndarray) -> None:
        """Integrate one depth frame taken at ``pose`` (x, y, theta) with intrinsics ``K``.

        Parameters
        ----------
        depth : (H, W) float, metres along the optical axis (0 = no return)
        pose : (3,) float, GPS + compass (m, m, rad)
        K : (3, 3) pinhole matrix for ``depth``'s shape
        """
        depth = np.asarray(depth, dtype=np.float32)
        if depth.ndim != 2:
            raise ValueError(f"depth must have shape (H, W), got {depth.shape}")
        d = np.where(depth > self.depth_max_m, 0.0, depth)
        pc = camera_points(d, K, stride=self.depth_stride)
        self._mark_self(pose)
        if len(pc) == 0:
            return
        pts = to_episode_frame(pc, pose, self.camera_height_m)
        h = pts[:, 2]
        is_obs = (h >= self.obstacle_min_m) & (h <= self.obstacle_max_m)
        # free-space fan, one ray per sampled column
        self._carve(d, pose, K)
        if is_obs.any():
            rc = self.to_cells(pts[is_obs, :2])
            self.obstacle[rc[:, 0], rc[:, 1]] = True
            self.explored[rc[:, 0], rc[:, 1]] = True

    def _carve(self, depth: np.ndarray, pose: np.ndarray, K: np.ndarray) -> None:
        H, W = depth.shape
        cols = np.arange(0, W, self.column_stride)
        if cols[-1] != W - 1:
            cols = np.append(cols, W - 1)
        rows = np.arange(0, H, self.depth_stride)
        sub = depth[np.ix_(rows, cols)].astype(np.float64)  # (h, c)
        valid = sub > 0
        fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
        lat = (cols[None, :] - cx) / fx  # right per unit forward
        up = -(rows[:, None] - cy) / fy * sub
        height = self.camera_height_m + up
        horiz = sub * np.sqrt(1.0 + lat**2)
        obs = valid & (height >= self.obstacle_min_m) & (height <= self.obstacle_max_m)
        floor = valid & (height < self.obstacle_min_m)
        r_obs = np.where(obs, horiz, np.inf).min(axis=0)
        r_floor = np.where(floor, horiz, 0.0).max(axis=0)
        rng = np.where(np.isfinite(r_obs), r_obs, r_floor)
        rng = np.clip(rng - self.cell_m, 0.0, self.depth_max_m)
        ang = -np.arctan(lat[0])  # positive = to the left
        th = float(pose[2]) + ang
        xs = float(pose[0]) + rng * np.cos(th)
        ys = float(pose[1]) + rng * np.sin(th)
        c = self.n // 2
        pr = np.concatenate([[pose[1]], ys]) / self.cell_m + c
        pcol = np.concatenate([[pose[0]], xs]) / self.cell_m + c
        r0, c0, fan = polygon_window(pr, pcol, (self.n, self.n))
        win = slice(r0, r0 + fan.shape[0]), slice(c0, c0 + fan.shape[1])
        self.free_seen[win] |= fan
        self.explored[win] |= fan

    def _mark_self(self, pose: np.ndarray, radius_m: float = 0.15) -> None:
        r, c = self.to_cell(pose[:2])
        k = int(math.ceil(radius_m / self.cell_m))
        sl = (slice(max(r - k, 0), r + k + 1), slice(max(c - k, 0), c + k + 1))
        self.free_seen[sl] = True
        self.explored[sl] = True

    def mark_collision(self, pose: np.ndarray, ahead_m: float = 0.2, width_m: float = 0.2):
        """Mark an obstacle patch ``ahead_m`` in front of the agent (after a blocked step)."""
        th = float(pose[2])
        c, s = math.cos(th), math.sin(th)
        cells = []
        for a in np.linspace(-width_m / 2, width_m / 2, 5):
            for f in (ahead_m, ahead_m + self.cell_m):
                x = pose[0] + f * c - a * s
                y = pose[1] + f * s + a * c
                cells.append((x, y))
        rc = self.to_cells(np.array(cells))
        self.obstacle[rc[:, 0], rc[:, 1]] = True
        self.explored[rc[:, 0], rc[:, 1]] = True

    def bbox(self, margin_cells: int = 20, extra_xy: np.ndarray | None = None):
        """Row/col slices of the explored area (plus ``extra_xy`` points) padded by a margin."""
        rows = np.flatnonzero(self.explored.any(axis=1))
        cols = np.flatnonzero(self.explored.any(axis=0))
        r0, r1 = (rows[0], rows[-1]) if len(rows) else (self.n // 2, self.n // 2)
        c0, c1 = (cols[0], cols[-1]) if len(cols) else (self.n // 2, self.n // 2)
        if extra_xy is not None and len(extra_xy):
            rc = self.to_cells(extra_xy)
            r0, r1 = min(r0, rc[:, 0].min()), max(r1, rc[:, 0].max())
            c0, c1 = min(c0, rc[:, 1].min()), max(c1, rc[:, 1].max())
        r0, c0 = max(r0 - margin_cells, 0), max(c0 - margin_cells, 0)
        r1, c1 = min(r1 + margin_cells + 1, self.n), min(c1 + margin_cells + 1, self.n)
        return slice(int(r0), int(r1)), slice(int(c0), int(c1))
