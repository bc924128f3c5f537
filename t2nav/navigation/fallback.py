"""What the agent does when no frontier is reachable: ``NavigatorConfig.no_frontier``.

Why it is needed (issue 25)
---------------------------
In benchmark v3, three val episodes never moved in any run (minihouse_0000 episode 1,
minihouse_0016 episode 161, minihouse_0020 episode 203). Each starts in a gap between a wall
and a piece of furniture that is wide enough for the agent (clearance 0.121-0.125 m from
the start, agent radius 0.10 m) but narrower than the planner's margin. The planner
(:class:`~t2nav.navigation.planner.Planner`) dilates the mapped obstacle cells by the agent
radius (2 map cells) and pools them to 10 cm planning cells, so a planning cell is free only
about 0.2 m from an obstacle. Only the agent's own planning cell and its free neighbours are
forced open, so after the first turn the agent's reachable set was 9, 6 and 72 planning cells:
the map held 3, 4 and 2 frontier clusters of at least ``frontier_min_cells``, but every
frontier cell had an infinite path length, every score was ``-inf``, the explorer reported
"no frontier", and the old behaviour (``"spin"``) turned in place until the step budget
ran out. ``t2nav episodes verify`` now flags such starts (:mod:`t2nav.worlds.generate.starts`).

The fallback (``"sample_goal"``, the default)
---------------------------------------------
When the explorer has no frontier, the agent plans on a *relaxed* planner: 5 cm planning
cells (``plan_factor`` 1), and only mapped obstacle cells block (agent radius 0 in the
planner; cells within ``inflate_m`` still cost ``soft_cost`` times more, so
paths keep away from walls where there is room). A gap the world lets the agent through is
then open on the map too; a collision marks the cells in front as obstacles, as always.

1. **Nearest frontier, when enclosed**: the navigator's planner reaches less than
   :data:`ENCLOSED_M2` (1 m^2) of the map from the agent, so frontiers exist beyond a gap it
   cannot plan through; this comes before any final guess (the house is not explored yet).
   Not enclosed, frontiers only the relaxed plan reaches lie in walls' margins or behind gaps
   in sparse wall points, and chasing them would waste the budget. The goal is the frontier
   cell (clusters of at least
   ``frontier_min_cells`` cells, not one the explorer gave up) with the shortest relaxed path
   from the agent. It is chosen again every ``frontier_interval_steps`` steps (the map grows
   as the agent moves); once the agent has left the gap, the normal explorer finds a frontier
   again and takes over, and the fallback is reset.
2. **Sampled goal** (UniGoal-style). Otherwise (not enclosed, or no frontier cell reachable
   even on the relaxed plan) the final guess begins if it may; without it (switched off, or
   no candidate seen) the goal is a cell of the map's
   window drawn uniformly among those at least :data:`SAMPLE_MIN_M` (1 m) of relaxed path
   from the agent (unknown cells included: the planner treats them as traversable), with a
   generator seeded by the episode seed; it is kept until reached (within 0.5 m), unreachable
   or :data:`SAMPLE_BUDGET_STEPS` old. Looking again from elsewhere can reveal what the
   map missed.
3. Nothing reachable at all: turn left, as ``"spin"`` does.

The same relaxed plan drives the approach to a target object when the navigator's own plan
finds no path from the agent's cell to it and the agent is enclosed
(:meth:`NoFrontierFallback.drive`): an agent still in its gap that sees a candidate would
otherwise turn toward it in place until ``approach_budget_steps`` ran out.

``"spin"`` is the behaviour of the shipped v3 runs (``t2nav.agent.canonical.BEFORE``): turn
left in place while no frontier is found. Deterministic: the sampled goal uses its own
seeded generator (the driving's escape turn keeps its own), ties go to the lowest index.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np

from t2nav.core.contracts import Action
from t2nav.mapping.frontiers import find_frontiers
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.navigation.config import NO_FRONTIER
from t2nav.navigation.driving import FieldFollower
from t2nav.navigation.exploration import Explorer
from t2nav.navigation.planner import Planner

__all__ = [
    "ENCLOSED_M2",
    "NoFrontierFallback",
    "SAMPLE_BUDGET_STEPS",
    "SAMPLE_MIN_M",
    "relaxed_planner",
]

#: A sampled goal lies at least this far along the relaxed path from the agent (metres).
SAMPLE_MIN_M = 1.0
#: A sampled goal is drawn again after this many steps.
SAMPLE_BUDGET_STEPS = 150
#: A goal closer than this (metres) is reached.
_REACHED_M = 0.5
#: The planner sees the agent enclosed when the region it can reach is smaller than this (m^2);
#: the same size as the pocket of ``t2nav.worlds.generate.starts``.
ENCLOSED_M2 = 1.0


def relaxed_planner(planner: Planner) -> Planner:
    """The planner of the fallback: ``planner``'s motion and margin, 5 cm cells, radius 0.

    Introduced in notebook 05.
    """
    return Planner(
        cell_m=planner.cell_m,
        plan_factor=1,
        inflate_m=planner.inflate_cells * planner.cell_m,
        unknown_cost=planner.unknown_cost,
        turn_angle_deg=math.degrees(planner.turn_rad),
        forward_step_m=planner.step_m,
        lookahead_m=planner.lookahead_m,
        margin_m=planner.margin_cells * planner.cell_m,
        agent_radius_m=0.0,
        soft_cost=planner.soft_cost,
    )


class NoFrontierFallback:
    """The agent's goal while the explorer finds no frontier (see the module docstring).

    Parameters
    ----------
    mode : str, one of :data:`NO_FRONTIER`
    planner : Planner, the navigator's (its motion and margins are copied)
    explorer : Explorer; the kit's ``min_cells``, ``interval_steps`` and ``bad`` list
        the fallback shares
    replan_interval_steps : int, the driving's re-solve interval
    inflate_m : float, the driving's stand-point margin, metres
    seed : int, seeds the sampled goals
    min_cells, interval_steps : int, the frontier size and re-choice interval of an explorer
        that has none of its own (``frontier_min_cells``, ``frontier_interval_steps``)

    Attributes
    ----------
    goal : (2,) float or None, the fallback's current goal, metres
    kind : str or None, ``"frontier"`` or ``"sampled"``
    steps_active : int, steps the fallback drove toward a goal so far in this episode

    Introduced in notebook 05.
    """

    def __init__(
        self,
        mode: str,
        planner: Planner,
        explorer: Explorer,
        replan_interval_steps: int,
        inflate_m: float,
        seed: int = 0,
        min_cells: int = 8,
        interval_steps: int = 10,
    ) -> None:
        if mode not in NO_FRONTIER:
            raise ValueError(
                f"NavigatorConfig.no_frontier must be one of {NO_FRONTIER}, got {mode!r}"
            )
        self.mode = mode
        self.explorer = explorer
        # an explorer without the kit's list of given-up places (unigoal keeps no memory):
        # the fallback keeps its own, so its relaxed goals are still never chosen twice
        self.bad: list[np.ndarray] = getattr(explorer, "bad", [])
        self.min_cells = int(getattr(explorer, "min_cells", min_cells))
        self.interval_steps = int(getattr(explorer, "interval_steps", interval_steps))
        self.base = planner
        self._enclosed: tuple[int, bool] | None = None
        self.planner = relaxed_planner(planner) if mode != "spin" else None
        self.driver = (
            FieldFollower(self.planner, replan_interval_steps, inflate_m, seed=seed)
            if self.planner is not None
            else None
        )
        self.rng = np.random.default_rng((int(seed), 0x5A3F))
        self.goal: np.ndarray | None = None
        self.kind: str | None = None
        self.since = 0
        self.steps_active = 0

    def reset(self) -> None:
        """The explorer found a frontier again: forget the fallback goal."""
        self.goal, self.kind = None, None

    def record(self, action: Action, xy: np.ndarray) -> None:
        """Remember the step's action and position (for the driving's stuck test)."""
        if self.driver is not None:
            self.driver.record(action, xy)

    def invalidate(self) -> None:
        """Re-solve the field at the next step (after a collision)."""
        if self.driver is not None:
            self.driver.invalidate()

    def act(self, occ: OccupancyMap, pose: np.ndarray, step: int, sample: bool = True):
        """(action, goal (2,) metres or None) while no frontier is found at ``step``.

        ``sample`` False: only a frontier goal (the navigator asks before a final guess,
        since a frontier on the relaxed plan means the house is not explored yet); goal None
        when there is none (or a sampled goal is being followed).
        """
        if self.mode == "spin":
            return Action.TURN_LEFT, None
        xy = np.asarray(pose[:2], dtype=np.float64)
        if self._due(xy, step):
            self._choose(occ, xy, step, sample)
        if self.goal is None or (self.kind == "sampled" and not sample):
            return Action.TURN_LEFT, None
        key = (self.kind, (float(self.goal[0]), float(self.goal[1])))
        action, reachable = self.drive(occ, self.goal[None, :], key, pose, step)
        if not reachable:
            self._give_up()
            return Action.TURN_LEFT, None
        self.steps_active += 1
        return action, self.goal

    def enclosed(self, occ: OccupancyMap, xy: np.ndarray, step: int) -> bool:
        """True when the navigator's planner can reach less than :data:`ENCLOSED_M2` of the
        map from ``xy`` (2,) metres (solved once per ``step``)."""
        if self._enclosed is None or self._enclosed[0] != step:
            fld = self.base.field_from(occ, xy)
            side = self.base.cell_m * self.base.factor
            area = float(np.isfinite(fld.dist).sum()) * side * side
            self._enclosed = (step, area < ENCLOSED_M2)
        return self._enclosed[1]

    def drive(self, occ: OccupancyMap, targets, key: tuple, pose, step: int):
        """(action, reachable) toward ``targets`` (n, 2) metres on the relaxed plan.

        Also used by the navigator when its own plan finds no path from the agent's cell
        to a target (an agent in a gap narrower than the planner's margin). With ``"spin"``:
        ``(TURN_LEFT, False)``.
        """
        if self.driver is None:
            return Action.TURN_LEFT, False
        action, reachable = self.driver.go(occ, targets, key, pose, step)
        return (action if reachable else Action.TURN_LEFT), reachable

    # ------------------------------------------------------------------ goals
    def _due(self, xy: np.ndarray, step: int) -> bool:
        if self.goal is None:
            return True
        if float(np.hypot(*(self.goal - xy))) < _REACHED_M:
            self._give_up()
            return True
        budget = self.interval_steps if self.kind == "frontier" else SAMPLE_BUDGET_STEPS
        return step - self.since >= budget

    def _give_up(self) -> None:
        """The goal was reached or cannot be reached: never choose it again."""
        if self.goal is not None:
            self.bad.append(self.goal.copy())
        self.goal, self.kind = None, None

    def _choose(self, occ: OccupancyMap, xy: np.ndarray, step: int, sample: bool) -> None:
        self.since = step
        bad = self.bad
        fr = find_frontiers(occ, min_size=self.min_cells)
        cells = [f.cells_xy for f in fr if not any(np.hypot(*(f.xy - b)) < 0.5 for b in bad)]
        pts = np.vstack(cells) if cells else np.zeros((0, 2))
        fld = self.planner.field_from(occ, xy, extra_xy=pts if len(pts) else None)
        if len(pts) and self.enclosed(occ, xy, step):
            d = np.array([fld.at(p) for p in pts])
            if np.isfinite(d).any():
                self.goal, self.kind = pts[int(np.argmin(d))].copy(), "frontier"
                return
        if not sample:
            self.goal, self.kind = None, None
            return
        rr, cc = np.nonzero(np.isfinite(fld.dist) & (fld.dist >= SAMPLE_MIN_M))
        cand = np.stack(fld.xy(rr, cc), axis=1) if len(rr) else np.zeros((0, 2))
        for b in bad:  # never a goal given up before
            cand = cand[np.hypot(*(cand - b).T) >= _REACHED_M]
        if not len(cand):
            self.goal, self.kind = None, None
            return
        self.goal = cand[int(self.rng.integers(len(cand)))].copy()
        self.kind = "sampled"
