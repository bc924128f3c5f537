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
        known = names("loop_response")
        if self.loop_response not in known:
            raise ValueError(
                f"NavigatorConfig.loop_response must be one of {known}, got {self.loop_response!r}"
            )
