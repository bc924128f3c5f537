"""UniGoal's frontier choice: the nearest frontier cell at least 3 m away, re-chosen every 40 steps.

:class:`UniGoalExplorer` (``NavigatorConfig.explorer = "unigoal"``) follows ``get_goal`` of
UniGoal's ``src/graph/graph.py`` as read for issue 27 (the facts are in the kit's notes; no code
is copied):

- **Frontier cells**: free cells of the agent's map with an unknown 4-neighbour, outside the
  obstacles dilated by a disc of ``unigoal_obstacle_dilate_cells`` (4) cells. No clustering and
  no minimum size: every cell is scored.
- **Distance** ``d``: geodesic metres from the agent on the planner's blocked cells with unit
  cost (UniGoal's FMM on its traversible map; unknown cells are traversable), not the kit's
  weighted field. Unreachable cells are dropped, and so are cells with ``d`` below
  ``unigoal_min_dist_m`` (3 m).
- **Score** ``10 - (clip(d, 0, 13) - 3)`` (10 at 3 m, 8 at 5 m, 0 from 13 m on), so the
  nearest cell wins; :func:`unigoal_scores`. Ties (every cell beyond 13 m scores 0) go to the
  nearer cell, then raster order (UniGoal's argmax would take the first cell in raster order
  of its whole map).
- **Goal position**: where the matcher predicts one (the kit's best candidate, if any), each
  cell gains ``1 - (clip(d_goal, 0, 13) - 3) / 10``, capped at 1 point ("at most 1"), with
  ``d_goal`` the straight-line metres from the cell to that position; :func:`goal_bonus`.
- **Re-choice**: every ``unigoal_replan_steps`` (40, UniGoal's ``num_local_steps``) steps, or
  once the agent is within ``unigoal_reached_m`` (0.5 m, UniGoal's 10 cells) of the goal, or
  when the navigator gives the goal up (unreachable) or a loop response asks for it.
- **Nothing else**: no memory of earlier goals, no hysteresis, no gain or evidence term.
  UniGoal also filters cells by a ``num_of_goal < 3`` count; reading its code, nothing in
  that file increments the count, so the filter never removes a cell and is left out.
- **When every frontier is nearer than 3 m** UniGoal has no cell to score; this explorer then
  takes the nearest reachable frontier cell (a choice of the kit: the alternative, no goal,
  would end exploration while frontiers are in reach).

Loop responses act through :class:`~t2nav.navigation.loop_memory.LoopMemory` at 1 point per
metre of path (the score's slope).

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage.graph import MCP_Geometric

from t2nav.mapping.frontiers import near4
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.dilation import ObstacleDilation
from t2nav.navigation.distance_field import DistanceField, disk
from t2nav.navigation.loop_memory import BLACKLIST_COST_M, LoopMemory, field_at
from t2nav.navigation.planner import Planner

__all__ = ["UniGoalExplorer", "frontier_cells", "goal_bonus", "unigoal_explorer", "unigoal_scores"]

_NEVER = -(10**9)
#: UniGoal's score per metre of path.
UNIGOAL_PER_M = 1.0


def unigoal_scores(d: np.ndarray, min_dist_m: float = 3.0, max_dist_m: float = 13.0):
    """UniGoal's frontier score ``10 - (clip(d, 0, 13) - 3)`` of distances ``d`` (n,) metres.

    Generalised as ``(max - min) - (clip(d, 0, max) - min)``; ``-inf`` where ``d`` is below
    ``min_dist_m`` or infinite (the cell is dropped). ``d`` = 3, 5, 14 m score 10, 8, 0.

    Introduced in notebook 05.
    """
    d = np.asarray(d, dtype=np.float64)
    s = (max_dist_m - min_dist_m) - (np.clip(d, 0.0, max_dist_m) - min_dist_m)
    return np.where(np.isfinite(d) & (d >= min_dist_m), s, -np.inf)


def goal_bonus(d_goal: np.ndarray, min_dist_m: float = 3.0, max_dist_m: float = 13.0):
    """The goal-position bonus ``1 - (clip(d_goal, 0, 13) - 3) / 10``, capped at 1 (n,).

    ``d_goal`` (n,) metres from each cell to the predicted goal position: 1 within 3 m,
    0.8 at 5 m, 0 from 13 m on.

    Introduced in notebook 05.
    """
    d = np.asarray(d_goal, dtype=np.float64)
    b = 1.0 - (np.clip(d, 0.0, max_dist_m) - min_dist_m) / (max_dist_m - min_dist_m)
    return np.minimum(b, 1.0)


def frontier_cells(occ, dilate_cells: int = 4, dilation: ObstacleDilation | None = None):
    """UniGoal's frontier cells of an occupancy map: (n, 2) episode (x, y) metres.

    Free cells with an unknown 4-neighbour, outside the obstacles dilated by a disc of
    ``dilate_cells`` cells; raster order of the map. ``dilation`` (optional) is an
    :class:`~t2nav.navigation.dilation.ObstacleDilation` by that one disc, kept between
    calls (the same cells, dilated only where the map changed).

    Introduced in notebook 05.
    """
    k = int(dilate_cells)
    if dilation is not None and (
        len(dilation.structures) != 1 or not np.array_equal(dilation.structures[0], disk(k))
    ):
        raise ValueError(f"frontier_cells: dilation must hold the one disc of {k} cells")
    rs, cs = occ.bbox(k + 2)
    obs = occ.obstacle[rs, cs]
    free = occ.free_seen[rs, cs] & ~obs
    near_unknown = near4(~occ.explored[rs, cs])
    if k > 0 and obs.any():
        if dilation is not None:
            obs = dilation.window(occ, rs, cs)[0]
        else:
            obs = ndimage.binary_dilation(obs, structure=disk(k))
    rr, cc = np.nonzero(free & near_unknown & ~obs)
    rc = np.stack([rr + rs.start, cc + cs.start], axis=1)
    return occ.to_xy(rc).reshape(-1, 2) if len(rc) else np.zeros((0, 2))


def geodesic_field(planner: Planner, occ, agent_xy, extra_xy: np.ndarray) -> DistanceField:
    """Unit-cost geodesic metres from the agent on the planner's blocked cells (UniGoal's FMM
    distance: every traversable cell, known or not, costs its length).

    Introduced in notebook 05.
    """
    agent_xy = np.asarray(agent_xy, dtype=np.float64)[:2]
    pts = np.vstack([np.asarray(extra_xy).reshape(-1, 2), agent_xy[None, :]])
    _, blocked, r0, c0 = planner.cost_grid(occ, pts, agent_xy)
    unit = np.where(blocked, np.inf, 1.0)
    fld = DistanceField(None, blocked, unit, r0, c0, planner.factor, planner.cell_m, occ.n)
    r, c = fld.coarse(agent_xy)
    cum, _ = MCP_Geometric(unit, fully_connected=True).find_costs([(r, c)])
    fld.dist = np.where(blocked, np.inf, cum * planner.cell_m * planner.factor)
    return fld


class UniGoalExplorer:
    """UniGoal's exploration goal of one episode (module docstring).

    Parameters
    ----------
    planner : Planner, its blocked cells bound the geodesic distance
    min_dist_m, max_dist_m : float, the score's 3 m and 13 m
    dilate_cells : int, obstacles dilated by this disc before frontier cells are taken
    replan_steps : int, re-choose at least this often
    reached_m : float, re-choose within this of the goal (m)

    Attributes
    ----------
    xy : (2,) float or None, the goal cell, metres
    selected_step : int, step of the last choice
    last_scores : (n,) float, the scores of the last choice's cells (after loop responses)
    last_cells : (n, 2) float, those cells, metres

    Introduced in notebook 05.
    """

    def __init__(
        self,
        planner: Planner,
        min_dist_m: float = NavigatorConfig.unigoal_min_dist_m,
        max_dist_m: float = NavigatorConfig.unigoal_max_dist_m,
        dilate_cells: int = NavigatorConfig.unigoal_obstacle_dilate_cells,
        replan_steps: int = NavigatorConfig.unigoal_replan_steps,
        reached_m: float = NavigatorConfig.unigoal_reached_m,
    ) -> None:
        if not max_dist_m > min_dist_m >= 0:
            raise ValueError(
                f"UniGoalExplorer: need max_dist_m ({max_dist_m}) > min_dist_m ({min_dist_m}) >= 0"
            )
        self.planner = planner
        self.min_dist_m, self.max_dist_m = float(min_dist_m), float(max_dist_m)
        self.dilate_cells = int(dilate_cells)
        k = self.dilate_cells
        self._dilation = ObstacleDilation((disk(k),)) if k > 0 else None
        self.replan_steps, self.reached_m = int(replan_steps), float(reached_m)
        self.xy: np.ndarray | None = None
        self.selected_step = _NEVER
        self._excluded: np.ndarray | None = None
        self.last_scores = np.zeros(0)
        self.last_cells = np.zeros((0, 2))

    def reselect_now(self) -> None:
        """Choose again at the next :meth:`select`."""
        self.selected_step = _NEVER

    def give_up_current(self) -> None:
        """The goal cannot be reached: choose again, without it (this once)."""
        self.drop_current()

    def drop_current(self) -> None:
        """A loop response drops the goal: choose again, without it (this once)."""
        if self.xy is not None:
            self._excluded = np.asarray(self.xy, dtype=float).copy()
        self.selected_step = _NEVER

    def due(self, xy, step: int) -> bool:
        """Whether :meth:`select` chooses anew at ``step`` for the agent at ``xy`` (2,) m."""
        if self.xy is None or step - self.selected_step >= self.replan_steps:
            return True
        return bool(np.hypot(*(np.asarray(xy)[:2] - self.xy)) < self.reached_m)

    def select(
        self,
        occ,
        xy,
        step: int,
        evidence_xy,
        evidence_w,
        blacklist,
        memory: LoopMemory | None = None,
        goal_xy: np.ndarray | None = None,
    ) -> bool:
        """Keep or re-choose the goal for the agent at ``xy`` (2,) m at ``step``.

        ``evidence_xy`` / ``evidence_w`` are unused (UniGoal has no evidence term);
        ``blacklist`` and ``memory`` are the loop responses'; ``goal_xy`` (2,) m is the
        predicted goal position or None. Returns True when a choice was made.
        """
        if not self.due(xy, step):
            return False
        self.selected_step = step
        cells = frontier_cells(occ, self.dilate_cells, self._dilation)
        if self._excluded is not None and len(cells):
            cells = cells[np.hypot(*(cells - self._excluded).T) >= self.reached_m]
        self._excluded = None
        if not len(cells):
            self.xy = None
            return False
        fld = geodesic_field(self.planner, occ, xy, cells)
        d = field_at(fld, cells)
        s = unigoal_scores(d, self.min_dist_m, self.max_dist_m)
        if not np.isfinite(s).any():  # every frontier nearer than 3 m: the nearest one
            s = np.where(np.isfinite(d), -d, -np.inf)
        if goal_xy is not None:
            dg = np.hypot(*(cells - np.asarray(goal_xy, dtype=float)[:2]).T)
            s = s + goal_bonus(dg, self.min_dist_m, self.max_dist_m)
        if blacklist is not None and len(blacklist):
            black = np.zeros(len(cells), dtype=bool)
            for c, r, _ in blacklist.active(step):
                black |= np.hypot(*(cells - c).T) <= r
            s = s - BLACKLIST_COST_M * UNIGOAL_PER_M * black
        if memory is not None and memory.acts(step):
            keep = np.isfinite(s)
            s[keep] = memory.adjust(s[keep], cells[keep], fld, step, UNIGOAL_PER_M)
        self.last_scores, self.last_cells = s, cells
        if not np.isfinite(s).any():
            self.xy = None
            return False
        order = np.lexsort((np.arange(len(s)), d, -s))  # best score, then nearer, then raster
        self.xy = cells[int(order[0])].copy()
        return True


def unigoal_explorer(config: NavigatorConfig, planner: Planner) -> UniGoalExplorer:
    """UniGoal's explorer (registered as ``"unigoal"``) from a ``NavigatorConfig``.

    Introduced in notebook 05.
    """
    return UniGoalExplorer(
        planner,
        min_dist_m=config.unigoal_min_dist_m,
        max_dist_m=config.unigoal_max_dist_m,
        dilate_cells=config.unigoal_obstacle_dilate_cells,
        replan_steps=config.unigoal_replan_steps,
        reached_m=config.unigoal_reached_m,
    )
