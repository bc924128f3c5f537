"""Deterministic local policy following a geodesic distance field on the occupancy map.

The planner turns :class:`~t2nav.mapping.occupancy.OccupancyMap` cells into a cost grid, solves
a distance field to the sub-goal with scikit-image's ``MCP_Geometric`` (wheel-only, exact
8-connected geodesics; scikit-fmm would need a compiler) and picks one discrete action.

Choices
-------
- **Coarse planning grid.** Obstacles dilated by the agent radius
  (``WorldConfig.agent_radius_m``) block; cells within
  ``inflate_m`` (0.15 m) of an obstacle cost ``soft_cost`` (4x) more, so paths keep a margin but
  an agent that starts or is pushed into the margin can still plan out of it. Both are
  computed on the 5 cm map and max-pooled by ``plan_factor`` (2: 10 cm cells), and the
  field is solved only inside the explored bounding box plus a margin: about 8 ms for a
  15 m house instead of 30+ ms on the full 5 cm map.
- **Unknown is traversable but dearer** (``unknown_cost`` = 2 x free): paths prefer seen
  floor, yet a target at the edge of the known map stays reachable.
- **Greedy over reachable headings.** See :meth:`Planner.act`: the heading whose next forward
  step lands lowest on the field wins; it depends on the position only, so turns cannot
  oscillate.
- **Carrot on the path** (fallback). The agent solves a tiny local geodesic around itself and takes,
  among cells within ``lookahead_m`` along free space and in straight line of sight (no
  blocked cell on the segment), the one with the lowest field value;
  it moves forward when that carrot lies within half a turn step of its heading and the
  cell one step ahead is free, otherwise it turns toward the carrot. A carrot found only
  through walls is impossible by construction (the local search is geodesic too).
- The agent's own cell is always traversable, so an agent pushed into the inflation band by
  a collision can leave it.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np
from skimage.draw import line as draw_line
from skimage.graph import MCP_Geometric

from t2nav.core.contracts import Action
from t2nav.core.frames import wrap_angle
from t2nav.mapping.config import MapConfig
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.dilation import ObstacleDilation, pool_any
from t2nav.navigation.distance_field import DistanceField, disk, nearest_open
from t2nav.worlds.config import WorldConfig

__all__ = ["Planner"]


class Planner:
    """Cost grid, distance fields and the discrete local policy.

    Parameters
    ----------
    cell_m : float, map cell size (m)
    plan_factor : int, fine cells per planning cell
    inflate_m : float, obstacle inflation radius (m)
    unknown_cost : float, cost of unknown cells relative to free ones
    turn_angle_deg, forward_step_m : float, the world's motion (deg, m)
    lookahead_m : float, carrot distance along the path (m)
    margin_m : float, margin of the solved window around the explored area (m)
    agent_radius_m : float, obstacles dilated by this block (m)
    soft_cost : float, cost factor of cells within ``inflate_m`` of an obstacle

    Defaults of the embodiment (motion, radius) are :class:`~t2nav.worlds.config.WorldConfig`'s,
    of the grid :class:`~t2nav.mapping.config.MapConfig`'s and of the planning
    :class:`~t2nav.navigation.config.NavigatorConfig`'s; the agent passes its configured values.

    Introduced in notebook 05.
    """

    def __init__(
        self,
        cell_m: float = MapConfig.cell_m,
        plan_factor: int = NavigatorConfig.plan_factor,
        inflate_m: float = NavigatorConfig.inflate_m,
        unknown_cost: float = 2.0,
        turn_angle_deg: float = WorldConfig.turn_angle_deg,
        forward_step_m: float = WorldConfig.forward_step_m,
        lookahead_m: float = 0.5,
        margin_m: float = 1.5,
        agent_radius_m: float = WorldConfig.agent_radius_m,
        soft_cost: float = 4.0,
    ) -> None:
        if plan_factor < 1:
            raise ValueError(f"plan_factor must be >= 1, got {plan_factor!r}")
        if not inflate_m >= agent_radius_m:
            raise ValueError(
                f"inflate_m ({inflate_m}) must be >= agent_radius_m ({agent_radius_m})"
            )
        self.cell_m = float(cell_m)
        self.factor = int(plan_factor)
        self.hard_cells = int(round(agent_radius_m / cell_m))
        self.inflate_cells = int(round(inflate_m / cell_m))
        self.unknown_cost = float(unknown_cost)
        self.soft_cost = float(soft_cost)
        self.turn_rad = math.radians(turn_angle_deg)
        #: turns of ``turn_angle_deg`` in one revolution (12 at 30 deg)
        self.turns_per_revolution = (
            int(round(2 * math.pi / self.turn_rad)) if self.turn_rad > 0 else 1
        )
        self.step_m = float(forward_step_m)
        self.lookahead_m = float(lookahead_m)
        self.margin_cells = int(round(margin_m / cell_m))
        self._hard = disk(self.hard_cells)
        self._soft = disk(self.inflate_cells)
        #: the obstacle dilations, kept between replans (:mod:`t2nav.navigation.dilation`)
        self._dilation = ObstacleDilation((self._hard, self._soft))

    # ------------------------------------------------------------------ grids
    def cost_grid(self, occ, extra_xy: np.ndarray | None = None, agent_xy=None):
        """Coarse cost grid for the explored window; returns (cost, blocked, r0, c0).

        Blocked: obstacles dilated by the agent radius. Cells within ``inflate_m`` of an
        obstacle cost ``soft_cost`` times more (so paths keep a margin, but an agent standing
        in the margin can still plan out of it); unknown cells cost ``unknown_cost``.
        """
        rs, cs = occ.bbox(self.margin_cells, extra_xy)
        f = self.factor
        r0, c0 = rs.start, cs.start
        h = min(rs.stop - r0, occ.n - r0) // f * f
        w = min(cs.stop - c0, occ.n - c0) // f * f
        win = slice(r0, r0 + h), slice(c0, c0 + w)
        obs = occ.obstacle[win]
        known = occ.explored[win]
        hard, soft = self._dilation.window(occ, *win)

        def pool(a):
            return pool_any(a, f)

        blocked = pool(hard)
        soft_c = pool(soft)
        known_c = pool(known)
        cost = np.where(known_c, 1.0, self.unknown_cost) * np.where(soft_c, self.soft_cost, 1.0)
        if agent_xy is not None:
            field = DistanceField(None, blocked, cost, r0, c0, f, self.cell_m, occ.n)
            ar, ac = field.coarse(agent_xy)
            raw = pool(obs)
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    rr, cc = ar + dr, ac + dc
                    if 0 <= rr < blocked.shape[0] and 0 <= cc < blocked.shape[1]:
                        if not raw[rr, cc] or (dr == 0 and dc == 0):
                            blocked[rr, cc] = False
        cost = np.where(blocked, np.inf, cost)
        return cost, blocked, r0, c0

    def field_to(self, occ, targets_xy: np.ndarray, agent_xy=None) -> DistanceField:
        """Distance field (metres) to the nearest of ``targets_xy`` (n, 2) episode metres.

        Targets on blocked cells are moved to the nearest unblocked coarse cell.
        """
        targets_xy = np.asarray(targets_xy, dtype=np.float64).reshape(-1, 2)
        if len(targets_xy) == 0:
            raise ValueError("targets_xy must hold at least one (x, y) point")
        extra = targets_xy if agent_xy is None else np.vstack([targets_xy, agent_xy])
        cost, blocked, r0, c0 = self.cost_grid(occ, extra, agent_xy)
        fld = DistanceField(None, blocked, cost, r0, c0, self.factor, self.cell_m, occ.n)
        starts = []
        for xy in targets_xy:
            r, c = fld.coarse(xy)
            r = min(max(r, 0), cost.shape[0] - 1)
            c = min(max(c, 0), cost.shape[1] - 1)
            if blocked[r, c]:
                r, c = nearest_open(blocked, r, c)
            if r is not None:
                starts.append((r, c))
        if not starts:
            dist = np.full(cost.shape, np.inf)
        else:
            mcp = MCP_Geometric(cost, fully_connected=True)
            cum, _ = mcp.find_costs(sorted(set(starts)))
            dist = np.where(blocked, np.inf, cum * self.cell_m * self.factor)
        fld.dist = dist
        return fld

    def field_from(self, occ, agent_xy, extra_xy: np.ndarray | None = None) -> DistanceField:
        """Distance field (metres) from the agent, for scoring frontiers by path length.

        ``extra_xy`` (n, 2) are points the window must include (e.g. frontier cells).
        """
        agent_xy = np.asarray(agent_xy, dtype=np.float64)[:2]
        pts = agent_xy[None, :] if extra_xy is None else np.vstack([extra_xy, agent_xy])
        cost, blocked, r0, c0 = self.cost_grid(occ, pts, agent_xy)
        fld = DistanceField(None, blocked, cost, r0, c0, self.factor, self.cell_m, occ.n)
        r, c = fld.coarse(agent_xy)
        mcp = MCP_Geometric(cost, fully_connected=True)
        cum, _ = mcp.find_costs([(r, c)])
        fld.dist = np.where(blocked, np.inf, cum * self.cell_m * self.factor)
        return fld

    # ------------------------------------------------------------------ policy
    def carrot(self, field: DistanceField, agent_xy) -> np.ndarray | None:
        """The lowest-field point within ``lookahead_m`` of the agent along free space."""
        ar, ac = field.coarse(agent_xy)
        if not field.inside(ar, ac):
            return None
        k = int(math.ceil(self.lookahead_m / (self.cell_m * self.factor))) + 1
        r0, r1 = max(ar - k, 0), min(ar + k + 1, field.dist.shape[0])
        c0, c1 = max(ac - k, 0), min(ac + k + 1, field.dist.shape[1])
        local = field.cost[r0:r1, c0:c1].copy()
        local[ar - r0, ac - c0] = 1.0
        mcp = MCP_Geometric(np.where(np.isfinite(local), 1.0, np.inf), fully_connected=True)
        near, _ = mcp.find_costs([(ar - r0, ac - c0)])
        near = near * self.cell_m * self.factor
        reach = near <= self.lookahead_m + 1e-9
        vals = np.where(reach, field.dist[r0:r1, c0:c1], np.inf)
        if not np.isfinite(vals).any():
            return None
        # lowest field value with a straight free line from the agent; ties broken by the
        # shorter local path, then raster order
        score = (vals + 1e-3 * near).ravel()
        blocked = ~np.isfinite(local)
        blocked[ar - r0, ac - c0] = False
        for i in np.argsort(score, kind="stable"):
            if not np.isfinite(score[i]):
                break
            r, c = divmod(int(i), vals.shape[1])
            rr, cc = draw_line(ar - r0, ac - c0, r, c)
            if not blocked[rr, cc].any():
                return field.xy(r + r0, c + c0)
        return None

    def act(self, field: DistanceField, pose: np.ndarray) -> tuple[Action, np.ndarray | None]:
        """One discrete action toward the field's target from ``pose``; also the aim point.

        Each heading reachable by turns (``theta + k * turn``, k = -5..6) is scored by the
        field value where one forward step along it would land (its swept segment must be
        free) plus 2 cm per turn; the best heading wins: MOVE_FORWARD if it is the current
        one, else a turn toward it (the shorter way). The choice depends on the position only,
        so turning in place cannot oscillate. Without a heading that makes progress the carrot
        rule decides (:meth:`carrot`).
        """
        xy = np.asarray(pose[:2], dtype=np.float64)
        th = float(pose[2])
        v0 = field.at(xy)
        best_k, best_v, best_p = None, math.inf, None
        n_turns = self.turns_per_revolution
        ks = [0]
        for j in range(1, n_turns // 2 + 1):
            ks += [j, -j] if j < n_turns - j else [j]
        for k in ks:
            h = th + k * self.turn_rad
            d = np.array([math.cos(h), math.sin(h)])
            ok = True
            for frac in (0.4, 0.7, 1.0):
                r, c = field.coarse(xy + frac * self.step_m * d)
                if not field.inside(r, c) or field.blocked[r, c]:
                    ok = False
                    break
            if not ok:
                continue
            p1 = xy + self.step_m * d
            v = field.at(p1) + 0.02 * abs(k)
            if v < best_v - 1e-9:
                best_k, best_v, best_p = k, v, p1
        if best_k is not None and field.at(best_p) < v0 - 1e-3:
            if best_k == 0:
                return Action.MOVE_FORWARD, best_p
            return (Action.TURN_LEFT if best_k > 0 else Action.TURN_RIGHT), best_p
        target = self.carrot(field, xy)
        if target is None:
            return Action.TURN_LEFT, None
        dv = target - xy
        if float(np.hypot(dv[0], dv[1])) < 1e-6:
            return Action.TURN_LEFT, target
        err = float(wrap_angle(math.atan2(dv[1], dv[0]) - th))
        if abs(err) <= self.turn_rad / 2.0 + 1e-6:
            return Action.MOVE_FORWARD, target
        return (Action.TURN_LEFT if err > 0 else Action.TURN_RIGHT), target
