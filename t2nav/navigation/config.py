"""Navigator configuration: approach, verification, stop, final guess, exploration, planning.

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass

from t2nav.core.registry import names

__all__ = ["NO_FRONTIER", "NavigatorConfig"]

#: The choices of ``NavigatorConfig.no_frontier`` (:mod:`t2nav.navigation.fallback`).
NO_FRONTIER = ("sample_goal", "spin")


@dataclass(frozen=True)
class NavigatorConfig:
    """Settings of :class:`t2nav.navigation.navigator.Navigator` and its planner.

    Tags as in :class:`t2nav.agent.config.AgentConfig`. ``verify_score = None`` stands for the
    value calibrated for the agent's perception (``AgentConfig.verify_threshold()``); the
    navigator itself is built with a resolved value (``AgentConfig.navigator_config()``).

    Introduced in notebook 05.
    """

    # --- mapping, planning (t2nav.navigation.planner, .driving, .exploration)
    inflate_m: float = 0.15  # design: cells closer to obstacles cost 4x (radius blocks)
    plan_factor: int = 2  # design: planning cells are plan_factor x map cells (10 cm)
    init_spin: bool = True  # design: look around (one full turn) before moving
    replan_interval_steps: int = 4  # design: recompute the distance field this often
    frontier_interval_steps: int = 10  # design: re-select the exploration frontier this often
    frontier_min_cells: int = 8  # design: smaller frontier clusters (under 0.4 m) are noise
    # design (issue 25; "spin" before it): no frontier reachable -> go to the nearest frontier
    # on a relaxed plan, else to a seeded goal sampled on the map (t2nav.navigation.fallback)
    no_frontier: str = "sample_goal"
    # --- which explorer chooses the frontier (design; t2nav.navigation.exploration, .unigoal)
    explorer: str = "kit"  # design: a registered explorer ("kit", "unigoal")
    # the kit's three anti-loop rules (design; on = the kit's behaviour since v1)
    kit_skip_reached: bool = True  # design: a reached frontier is never picked again
    kit_hysteresis: bool = True  # design: keep the current frontier within 0.2 of the best
    kit_gain_evidence: bool = True  # design: information-gain and goal-evidence terms
    # UniGoal's get_goal (unigoal: src/graph/graph.py, read for issue 27)
    unigoal_min_dist_m: float = 3.0  # unigoal: frontier cells nearer than this are dropped
    unigoal_max_dist_m: float = 13.0  # unigoal: distances are clipped at this
    unigoal_obstacle_dilate_cells: int = 4  # unigoal: obstacles dilated by this disc (cells)
    unigoal_replan_steps: int = 40  # unigoal: re-choose the goal this often (num_local_steps)
    unigoal_reached_m: float = 0.5  # unigoal: re-choose within this of the goal (10 cells)
    # --- approach, verification and stop (t2nav.navigation.verification)
    approach_score: float = 0.2  # train: candidates at or above this are approached
    verify_score: float | None = None  # train: None = VERIFY_SCORES[perception]
    verify_max_turns: int = 3  # design: turns spent centring the candidate before judging
    switch_margin: float = 0.15  # ci: another candidate must lead by this to switch target
    stop_distance_m: float = 0.8  # design: verify / stop within this distance of the object
    approach_budget_steps: int = 150  # design: give up a candidate not reached by then
    # train (t2nav calibrate --guess-grid; was 0.8 by design): after this fraction of
    # max_steps, go back to the best candidate seen
    final_guess_frac: float = 0.6
    # --- TSLC response (design; t2nav.navigation.loop_responses)
    loop_response: str = "blacklist"  # design: a registered loop response
    blacklist_radius_m: float = 2.0  # design: region around the matched earlier position
    blacklist_steps: int = 60  # design: how long a loop region stays blacklisted
    # visited_cost: each confirmed loop location costs the frontiers whose path crosses it
    visited_radius_m: float = 1.0  # design: a path crosses a location within this (revisit r)
    visited_cost_m: float = 4.0  # design: path metres added per crossed location
    # redirect: drop the frontier, penalise frontiers near the cycle's centroid for a while
    redirect_margin_m: float = 1.0  # design: penalised out to the cycle's extent plus this
    redirect_cost_m: float = 6.0  # design: path metres added at the centroid (0 at the edge)
    redirect_steps: int = 60  # design: how long a cycle stays penalised (as blacklist_steps)
    # authors: the released code's response ("paper": its released code; radius, duration read)
    authors_min_confidence: float = 0.7  # paper: respond to detections above this confidence
    authors_factor: float = 0.3  # paper: scores near the current pose are multiplied by this
    authors_radius_m: float = 1.5  # design: the code's 30 cells at 5 cm (its units mixed)
    authors_window_steps: int = 30  # paper: its 30-pose window, read as how long it acts

    def __post_init__(self) -> None:
        if int(self.plan_factor) < 1:
            raise ValueError(f"NavigatorConfig.plan_factor must be >= 1, got {self.plan_factor!r}")
        if int(self.verify_max_turns) < 0:
            raise ValueError(
                f"NavigatorConfig.verify_max_turns must be >= 0, got {self.verify_max_turns!r}"
            )
        if self.no_frontier not in NO_FRONTIER:
            raise ValueError(
                f"NavigatorConfig.no_frontier must be one of {NO_FRONTIER}, "
                f"got {self.no_frontier!r}"
            )
        if self.explorer not in names("explorer"):
            raise ValueError(
                f"NavigatorConfig.explorer must be one of {names('explorer')}, "
                f"got {self.explorer!r}"
            )
        if not 0.0 < float(self.authors_factor) <= 1.0:
            raise ValueError(
                f"NavigatorConfig.authors_factor must be in (0, 1], got {self.authors_factor!r}"
            )
        if int(self.unigoal_replan_steps) < 1:
            raise ValueError(
                "NavigatorConfig.unigoal_replan_steps must be >= 1, got "
                f"{self.unigoal_replan_steps!r}"
            )
        known = names("loop_response")
        if self.loop_response not in known:
            raise ValueError(
                f"NavigatorConfig.loop_response must be one of {known}, got {self.loop_response!r}"
            )
