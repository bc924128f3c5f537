"""The agent's decisions: target choice, verification and stop, final guess, exploration.

:class:`Navigator` turns one step's decision scores into a sub-goal and a discrete action.
It owns its state (target, rejected candidates, the TSLC blacklist, the exploration frontier
of :mod:`t2nav.navigation.exploration`, the driving of :mod:`t2nav.navigation.driving`) and is
given the episode's map, scene graph, beliefs and goal graph when it is built.

Decision rules (documented choices)
-----------------------------------
- **Look around first**: one full turn of left turns (12 at 30 deg) before moving, all
  configurations.
- **Target** (:func:`t2nav.navigation.targets.target_choice`): the best non-rejected
  goal-category node by decision score (TeRM: belief) at >= ``approach_score``, or one not
  yet encoded; kept unless another leads it by ``switch_margin``.
- **Verify and stop** (:mod:`t2nav.navigation.verification`): within ``stop_distance_m`` of
  the target and seeing it, turn to frame it (bounded), have the framed view re-encoded
  (:meth:`Navigator.verification_view`, called by the agent before matching) and STOP if the
  re-encoded decision score is >= ``verify_threshold()`` (and TeRM's reading allows it:
  :meth:`t2nav.memory.beliefs.CandidateBeliefs.stop_ok`, always for the default
  ``frame_mean``), otherwise reject it and go on. Within
  range but not in view: turn toward it (at most one full turn). A target not reached within
  ``approach_budget_steps`` is rejected.
- **Final guess**: when no frontier is left, or ``final_guess_frac`` (80%) of the step budget
  is spent with candidates rejected, the agent returns to the best goal-category candidate
  seen (rejected ones included, by their best score), verifies it the same way and stops
  there whatever its score: a stop at the most likely instance can succeed, running out the
  budget cannot. Such stops are counted apart (``stop_kind = "final_guess"``). With the
  switch off (``allow_final_guess = False``, ``AgentConfig.final_guess = "off"``) the phase
  never begins: the agent keeps exploring (or turning in place) until the budget ends.
- **No frontier** (``no_frontier``, :mod:`t2nav.navigation.fallback`): an enclosed agent
  heads for the nearest frontier on a relaxed plan; otherwise the final guess begins, else a
  seeded goal sampled on the map. ``"spin"`` (the v3 runs): the guess, or turning in place.
- **TSLC**: on a detection (:meth:`Navigator.on_loop`) the loop response of
  ``NavigatorConfig.loop_response`` acts (:mod:`t2nav.navigation.loop_responses`: by default
  the matched region is blacklisted in frontier scoring and the frontier re-selected).
- **Exploration**: the explorer of ``NavigatorConfig.explorer`` chooses the frontier (``kit``,
  :mod:`t2nav.navigation.exploration`; ``unigoal``, :mod:`t2nav.navigation.unigoal`, which is
  given the position of the matcher's best non-rejected candidate as the goal position).
- **Mode** (:attr:`Navigator.mode`, logged per step as ``StepRecord.mode``): after each
  decision, ``final_guess`` once the final guess began, else ``exploring`` without a target,
  ``verifying`` with the target within ``stop_distance_m`` (framing, judging, stopping) and
  ``approaching`` farther away. Loop truth labels revisits with it
  (:mod:`t2nav.evaluation.metrics.loops`).
- Determinism: no randomness is used except seeded generators for the escape turn of a stuck
  agent and the fallback's sampled goal; every tie is broken by index.

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np

from t2nav.core.contracts import Action
from t2nav.core.record import Verification
from t2nav.core.registry import lookup
from t2nav.core.timing import PartTimer
from t2nav.graphs.config import MatchingConfig
from t2nav.graphs.goal_graph import GoalGraph
from t2nav.graphs.matching import best_candidate
from t2nav.graphs.relations import bearing
from t2nav.graphs.scene_graph import SceneGraph
from t2nav.mapping.frontiers import Blacklist
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.memory.beliefs import CandidateBeliefs
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.decision import Decision
from t2nav.navigation.driving import FieldFollower, approach_ring
from t2nav.navigation.exploration import Explorer
from t2nav.navigation.fallback import NoFrontierFallback
from t2nav.navigation.loop_memory import LoopContext, LoopMemory
from t2nav.navigation.planner import Planner
from t2nav.navigation.targets import final_guess_scores, goal_position, target_choice
from t2nav.navigation.verification import Verifier

__all__ = ["Navigator"]


class Navigator:
    """Target, verification, final guess and exploration of one episode.

    Parameters
    ----------
    config : NavigatorConfig, approach, verify and switch thresholds, budgets, frontier,
        planning and loop-response settings; its ``verify_score`` resolved (not None)
    matching : MatchingConfig, the candidate scores of the final guess
    planner : Planner, distance fields and the local policy
    occ, sg, beliefs, goal_graph : the episode's occupancy map, scene graph, candidate beliefs
        and goal graph (read, never written)
    max_steps : int, the world's step budget (for the final guess)
    seed : int, seeds the escape turn of a stuck agent
    timer : PartTimer, optional; times the ``frontiers`` and ``planning`` parts
    allow_final_guess : bool, False: never enter the final-guess phase

    Attributes
    ----------
    target : int or None, the candidate node approached
    rejected : set of int, candidates verified as wrong or given up
    final_guess : bool, the agent is on its final guess
    mode : str, one of :data:`t2nav.core.record.MODES`, set by each :meth:`decide`
    score_filter : callable or None, maps the final guess's candidate scores (node id ->
        score) to others (the agent's recognition oracle sets it; None otherwise)
    blacklist : Blacklist, TSLC's loop regions (``loop_memory.blacklist``)
    loop_memory : LoopMemory, what the loop responses left for the frontier choice
    loop_response : LoopResponse, what a loop detection does (``config.loop_response``)
    explorer : Explorer, the exploration frontier (``config.explorer``)
    trail : list of (2,) float, the agent's position at each decided step, metres
    driver : FieldFollower, the distance field toward the sub-goal and the escape turn
    verifier : Verifier, the framing and judging of the target before STOP

    Introduced in notebook 05.
    """

    def __init__(
        self,
        config: NavigatorConfig,
        matching: MatchingConfig,
        planner: Planner,
        occ: OccupancyMap,
        sg: SceneGraph,
        beliefs: CandidateBeliefs,
        goal_graph: GoalGraph,
        max_steps: int,
        seed: int = 0,
        timer: PartTimer | None = None,
        allow_final_guess: bool = True,
    ) -> None:
        if config.verify_score is None:
            raise ValueError(
                "Navigator: NavigatorConfig.verify_score is None; resolve the perception's "
                "calibrated value first (AgentConfig.navigator_config())"
            )
        self.config = config
        self.matching = matching
        self.planner = planner
        self.occ, self.sg, self.beliefs, self.goal_graph = occ, sg, beliefs, goal_graph
        self.max_steps = int(max_steps)
        self.allow_final_guess = bool(allow_final_guess)
        self.timer = timer if timer is not None else PartTimer()
        self.full_turn = planner.turns_per_revolution
        self.blacklist = Blacklist()
        self.loop_memory = LoopMemory(self.blacklist)
        self.loop_response = lookup("loop_response", config.loop_response)(config)
        self.explorer: Explorer = lookup("explorer", config.explorer)(config, planner)
        self.trail: list[np.ndarray] = []
        self.rejected: set[int] = set()
        self.reject_scores: dict[int, float] = {}
        self.target: int | None = None
        self.target_since = 0
        self.turns_to_find = 0
        self.final_guess = False
        self.mode = "exploring"
        self.score_filter = None  # recognition oracle: candidate scores -> the truth
        self.driver = FieldFollower(
            planner, config.replan_interval_steps, config.inflate_m, seed=seed
        )
        self.verifier = Verifier(config.verify_score, config.verify_max_turns)
        self.fallback = NoFrontierFallback(
            config.no_frontier,
            planner,
            self.explorer,
            config.replan_interval_steps,
            config.inflate_m,
            seed=seed,
            min_cells=config.frontier_min_cells,
            interval_steps=config.frontier_interval_steps,
        )

    # ------------------------------------------------------------------ events
    def bumped(self, collided: bool) -> bool:
        """True when the last MOVE_FORWARD was blocked (the field is then re-solved)."""
        if collided and self.driver.last_action == Action.MOVE_FORWARD:
            self.driver.invalidate()
            self.fallback.invalidate()
            return True
        return False

    def on_loop(
        self,
        matched_xy: np.ndarray,
        step: int,
        confidence: float | None = 1.0,
        matched_step: int | None = None,
        pose: np.ndarray | None = None,
    ) -> None:
        """The loop response to a detection at ``step`` of the place ``matched_xy`` (2,) m
        (by default: blacklist the matched region, :mod:`t2nav.navigation.loop_responses`).

        ``confidence`` is the detection's, ``matched_step`` the matched place's step (the
        cycle runs from there to now, from :attr:`trail`), ``pose`` (3,) the agent's now.
        """
        loop = LoopContext.of(step, matched_xy, confidence, matched_step, pose, self.trail)
        self.loop_response.respond(loop, self.loop_memory, self.explorer)

    def verification_view(self, pose: np.ndarray, step: int) -> int | None:
        """The target whose current view is to be re-encoded for judging, or None.

        Called after the scene graph took this step's frame and before matching: the target
        is within ``stop_distance_m`` (of ``pose`` (3,)), in view and framed (or framing is
        over). The agent then calls :meth:`SceneGraph.reencode` on it.
        """
        if self.target is None or (self.config.init_spin and step < self.full_turn):
            return None
        node = self.sg.nodes[self.target]
        far = float(np.hypot(*(self._target_xy() - pose[:2]))) > self.config.stop_distance_m
        if node.visible_area <= 0 or far:
            return None
        if self.verifier.next_turn(node, self.sg.frame_hw[1]) is not None:
            return None
        self.verifier.mark_viewed(self.target, step)
        return self.target

    def _target_xy(self) -> np.ndarray:
        return self.beliefs.predicted_xy(self.target, self.sg.nodes[self.target].position, 1.0)

    # ------------------------------------------------------------------ step
    def decide(self, step: int, pose: np.ndarray, scores: dict[int, float], match) -> Decision:
        """Sub-goal and action at ``step`` from ``pose`` (3,) (m, m, rad).

        ``scores`` are the goal-category candidates' decision scores (node id -> score);
        ``match`` is this step's :class:`t2nav.graphs.matching.MatchResult` (its evidence
        pulls the frontiers).
        """
        xy = pose[:2]
        self.trail.append(np.asarray(xy, dtype=float).copy())
        d = self._decide(step, pose, xy, scores, match)
        self.driver.record(d.action, xy)
        self.fallback.record(d.action, xy)
        self.mode = self._mode(xy)
        return d

    def _mode(self, xy: np.ndarray) -> str:
        """The mode after a decision (see the module docstring)."""
        if self.final_guess:
            return "final_guess"
        if self.target is None:
            return "exploring"
        near = float(np.hypot(*(self._target_xy() - xy))) <= self.config.stop_distance_m
        return "verifying" if near else "approaching"

    def _decide(self, step, pose, xy, scores, match) -> Decision:
        if self.config.init_spin and step < self.full_turn:
            return Decision(Action.TURN_LEFT)
        self._choose_target(scores, step)
        check = None
        if self.target is not None:
            decision, check = self._approach(step, pose, xy, scores)
            if decision is not None:
                return decision
        return self._explore(step, pose, xy, match, check)

    def _approach(self, step, pose, xy, scores) -> tuple[Decision | None, Verification | None]:
        """Verify, turn toward or walk to the target; (None, check) once it is dropped."""
        cfg, check = self.config, None
        node = self.sg.nodes[self.target]
        goal_xy = self._target_xy()
        dist = float(np.hypot(*(goal_xy - xy)))
        if dist <= cfg.stop_distance_m and node.visible_area > 0:
            turn = self.verifier.next_turn(node, self.sg.frame_hw[1])
            if self.verifier.was_viewed(self.target, step):
                score = float(scores.get(self.target, 0.0))
                bound = self._term_stop_bound(score)
                check, kind = self.verifier.judge(
                    step, self.target, score, self.final_guess, bound=bound
                )
                if kind is not None:
                    return Decision(Action.STOP, goal_xy, check, stop_kind=kind), check
                self.reject_scores[self.target] = score
                self._drop_target()
                self.driver.invalidate()
            elif turn is not None:  # frame it first
                self.verifier.turned(turn)
                return Decision(turn, goal_xy), check
            # else: in range only since this step's beliefs; the next view is re-encoded
        elif dist <= cfg.stop_distance_m:
            self.turns_to_find += 1
            if self.turns_to_find > self.full_turn:
                self._drop_target()
            else:
                turn = Action.TURN_LEFT if bearing(pose, goal_xy) > 0 else Action.TURN_RIGHT
                return Decision(turn, goal_xy), check
        elif step - self.target_since > cfg.approach_budget_steps:
            self._drop_target()
        if self.target is None:
            return None, check
        action = self._go(approach_ring(goal_xy), ("target", self.target), pose, step)
        return Decision(action, goal_xy, check), check

    def _term_stop_bound(self, score: float) -> float:
        """TeRM's reading's condition on STOP at the target (issue 27), from its fresh close
        score (this step's re-encoded view): the highest verify threshold it allows. ``inf``
        for ``frame_mean`` and without TeRM, so the default agent's actions are today's."""
        close = self.beliefs.view_score(self.target, score)
        return self.beliefs.stop_bound(self.target, close)

    def _drop_target(self) -> None:
        self.rejected.add(self.target)
        self.target = None

    def _explore(self, step, pose, xy, match, check) -> Decision:
        """Head for the frontier, or go for the final guess."""
        cfg = self.config
        guess = None
        may_guess = self.allow_final_guess and not self.final_guess
        with self.timer.part("frontiers"):
            late = step >= cfg.final_guess_frac * self.max_steps
            if late and self.rejected and may_guess:
                guess = self._final_guess(pose, step)
            elif self.explorer.select(
                self.occ,
                xy,
                step,
                match.evidence_xy,
                match.evidence_w,
                self.blacklist,
                memory=self.loop_memory,
                goal_xy=goal_position(match, self.rejected, self.sg.nodes),
            ):
                self.driver.invalidate()  # a new frontier
        if self.final_guess and self.target is not None and guess is not None:
            ring = approach_ring(self.sg.nodes[self.target].position[:2])
            return Decision(self._go(ring, ("target", self.target), pose, step), None, check, guess)
        frontier = self.explorer.xy
        if frontier is None:  # NavigatorConfig.no_frontier: a relaxed frontier, else a guess
            with self.timer.part("planning"):
                action, goal = self.fallback.act(self.occ, pose, step, sample=False)
            if goal is not None:
                return Decision(action, goal, check, None)
            if may_guess:
                guess = self._final_guess(pose, step)
            if guess is not None:
                return Decision(Action.TURN_LEFT, None, check, guess)
            with self.timer.part("planning"):
                action, goal = self.fallback.act(self.occ, pose, step)
            return Decision(action, goal, check, None)
        self.fallback.reset()
        key = ("frontier", (float(frontier[0]), float(frontier[1])))
        return Decision(self._go(frontier[None, :], key, pose, step), frontier, check, guess)

    def _choose_target(self, scores, step) -> None:
        cfg = self.config
        what, node = target_choice(
            scores,
            self.rejected,
            self.sg.nodes,
            cfg.approach_score,
            cfg.switch_margin,
            self.target,
            self.final_guess,
        )
        if what == "switch":
            self.target, self.target_since = node, step
            self.verifier.new_target()
        elif what == "new":
            self.target = node
            self.target_since = step
            self.turns_to_find = 0
            self.verifier.new_target()
        elif what == "none":
            self.target = None

    def _final_guess(self, pose, step) -> int | None:
        """Go back to the best goal-category candidate, rejected ones included; its node id.

        Used when no frontier is left or ``final_guess_frac`` of the step budget is spent.
        """
        best = final_guess_scores(
            self.goal_graph,
            self.sg,
            self.occ,
            pose,
            self.matching,
            self.reject_scores,
            self.beliefs,
            self.score_filter,
        )
        if not best:
            return None
        self.final_guess = True
        self.target = best_candidate(best)
        self.rejected.discard(self.target)
        self.target_since = step
        self.turns_to_find = 0
        self.verifier.new_target()
        self.driver.invalidate()
        return self.target

    def _go(self, targets, key, pose, step) -> Action:
        with self.timer.part("planning"):
            action, reachable = self.driver.go(self.occ, targets, key, pose, step)
            if not reachable and key[0] == "frontier":
                self.explorer.give_up_current()
            elif not reachable and self.config.no_frontier != "spin":  # a target
                if self.fallback.enclosed(self.occ, pose[:2], step):
                    action, _ = self.fallback.drive(self.occ, targets, key, pose, step)
        return action
