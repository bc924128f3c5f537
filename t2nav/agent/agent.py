"""T2NavAgent: the training-free instance-image-navigation agent (paper Figure 2).

One step (:meth:`T2NavAgent.act`): detect (masks + labels) -> map (depth + pose) -> scene
graph (merge, features) -> staged matching against the goal graph -> candidate beliefs (TeRM
or latest view) -> loop detection every 10 steps (TSLC) -> decide (candidate or frontier
sub-goal, distance field) -> one discrete action. Detection and the scene-graph update run
every ``perception_interval_steps`` steps while exploring and every step while a candidate
is targeted (:meth:`T2NavAgent.perceives`). The four ablations run this same code;
``use_term`` and ``use_tslc`` only switch the belief rule and the loop detector. The
component oracles of the headroom runs (``recognition`` / ``loops`` = ``"oracle"``) read the
evaluation's :class:`t2nav.core.oracle.OracleChannel` through :mod:`t2nav.agent.oracles`; no
other configuration can open it (:meth:`T2NavAgent.open_oracle`). The agent's
:class:`~t2nav.core.contracts.Observation` carries no world truth; only an agent whose detector
reads ids (the oracle detector) accepts the :class:`t2nav.core.oracle.TruthChannel` through
which the episode loop hands it the id pass and the category table (:meth:`T2NavAgent.open_truth`).

The decision rules live in :class:`t2nav.navigation.navigator.Navigator`; the log is a typed
:class:`t2nav.core.record.AgentLog` (:mod:`t2nav.agent.log`).

Introduced in notebook 05.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from t2nav.agent.config import AgentConfig
from t2nav.agent.log import STEP_PARTS, TIMING_PARTS, loop_event, new_log, step_record
from t2nav.agent.oracles import AgentOracle
from t2nav.core.contracts import Action, Observation, Truth
from t2nav.core.frames import intrinsics_for
from t2nav.core.oracle import OracleChannel, TruthChannel
from t2nav.core.record import AgentLog, LoopEvent
from t2nav.core.timing import PartTimer
from t2nav.graphs.goal_graph import build_goal_graph
from t2nav.graphs.matching import match, stage_for
from t2nav.graphs.scene_graph import SceneGraph
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.memory.beliefs import CandidateBeliefs
from t2nav.navigation.navigator import Navigator
from t2nav.navigation.planner import Planner
from t2nav.perception.detectors import make_detector
from t2nav.perception.encoders import make_encoder
from t2nav.perception.reid.scorer import ReidScorer
from t2nav.topology.detector import LoopDetector
from t2nav.worlds.config import WorldConfig

__all__ = ["STEP_PARTS", "TIMING_PARTS", "T2NavAgent"]


class T2NavAgent:
    """The T²-Nav agent (implements :class:`t2nav.core.contracts.Agent`).

    Parameters
    ----------
    config : AgentConfig
    world_config : WorldConfig, the embodiment (camera, motion, radius, step budget)
    detector : Detector, optional (default :func:`t2nav.perception.detectors.make_detector`
        of ``config.detector``); only a detector whose ``reads_ids`` is True (the oracle) is
        given the world's id image and category table (through the
        :class:`~t2nav.core.oracle.TruthChannel`), any other sees RGB and depth only
    encoder : Encoder, optional (default :func:`t2nav.perception.encoders.make_encoder` of
        ``config.encoder``; built once and reused)

    Attributes (after :meth:`reset`)
    --------------------------------
    goal_graph, occ, sg, beliefs, loops (LoopDetector or None), navigator, log (AgentLog),
    oracle (AgentOracle or None: only with an oracle axis and an opened channel),
    truth (TruthChannel or None: only for a detector that reads ids)

    Introduced in notebook 05.
    """

    def __init__(
        self,
        config: AgentConfig | None = None,
        world_config: WorldConfig | None = None,
        detector=None,
        encoder=None,
    ) -> None:
        self.config = config if config is not None else AgentConfig()
        self.world_config = world_config if world_config is not None else WorldConfig()
        self.detector = detector if detector is not None else make_detector(self.config.detector)
        if not isinstance(getattr(self.detector, "reads_ids", None), bool):
            raise ValueError(
                f"T2NavAgent: detector {type(self.detector).__name__} has no bool 'reads_ids' "
                "(the t2nav.perception.types.Detector protocol)"
            )
        self.reads_ids = self.detector.reads_ids
        self.encoder = encoder if encoder is not None else make_encoder(self.config.encoder)
        wc, nav = self.world_config, self.config.navigator
        self.planner = Planner(
            cell_m=self.config.map.cell_m,
            plan_factor=nav.plan_factor,
            inflate_m=nav.inflate_m,
            turn_angle_deg=wc.turn_angle_deg,
            forward_step_m=wc.forward_step_m,
            agent_radius_m=wc.agent_radius_m,
        )
        self.log: AgentLog | None = None
        self.t = 0
        self.channel: OracleChannel | None = None
        self.oracle: AgentOracle | None = None
        self.truth: TruthChannel | None = None

    def open_truth(self, channel: TruthChannel) -> None:
        """Accept the episode loop's truth channel (before :meth:`reset`).

        Raises
        ------
        ValueError
            When the detector does not read ids (``reads_ids`` False): learned perception
            never receives the world's truth.
        """
        if not self.reads_ids:
            raise ValueError(
                f"T2NavAgent.open_truth: detector {type(self.detector).__name__} does not read "
                "ids (reads_ids False) and takes no world truth"
            )
        if not isinstance(channel, TruthChannel):
            raise ValueError(f"T2NavAgent.open_truth: expected a TruthChannel, got {channel!r}")
        self.truth = channel

    def _truth_of(self, observation: Observation, method: str) -> Truth | None:
        """This step's truth for an id-reading detector (None for any other)."""
        if not isinstance(observation, Observation):
            raise ValueError(
                f"T2NavAgent.{method}: expected the agent's Observation, got "
                f"{type(observation).__name__} (t2nav.agent.episode.observe splits a world's)"
            )
        if not self.reads_ids:
            return None
        if self.truth is None:
            raise ValueError(
                f"T2NavAgent.{method}: detector {type(self.detector).__name__} reads ids but no "
                "TruthChannel is open (t2nav.agent.episode.run_episode opens it)"
            )
        return self.truth.current(observation.step)

    def open_oracle(self, channel: OracleChannel) -> None:
        """Accept the evaluation's oracle channel (before :meth:`reset`).

        Raises
        ------
        ValueError
            When the configuration names no oracle axis (``recognition`` and ``loops`` are
            not ``"oracle"``): the kit's own configurations never receive oracle truth.
        """
        cfg = self.config
        if cfg.recognition != "oracle" and cfg.loop_mode() != "oracle":
            raise ValueError(
                "T2NavAgent.open_oracle: this configuration (recognition "
                f"{cfg.recognition!r}, loops {cfg.loop_mode()!r}) takes no oracle channel"
            )
        if not isinstance(channel, OracleChannel):
            raise ValueError(f"T2NavAgent.open_oracle: expected an OracleChannel, got {channel!r}")
        self.channel = channel

    # ------------------------------------------------------------------ episode
    def reset(self, observation: Observation, seed: int = 0) -> None:
        """Start an episode from its first observation (its ``goal`` holds the goal image)."""
        cfg, wc = self.config, self.world_config
        goal = observation.goal
        truth = self._truth_of(observation, "reset")
        goal_depth = goal_ids = None  # learned perception: no world truth reaches the detector
        if truth is not None:
            if not truth.categories:
                raise ValueError(
                    "the oracle detector needs the truth's categories (world id -> category); "
                    "the world left it empty"
                )
            self.detector.set_categories(truth.categories)
            goal_depth, goal_ids = truth.goal_depth, truth.goal_ids
        self.timer = PartTimer(TIMING_PARTS)
        self.occ = OccupancyMap.for_world(wc, cfg.map)
        self.sg = SceneGraph()
        self.beliefs = CandidateBeliefs(cfg.use_term, cfg.term)
        self.loops = LoopDetector(cfg.tslc) if cfg.loop_mode() == "tslc" else None
        rec, lo = cfg.recognition == "oracle", cfg.loop_mode() == "oracle"
        self.oracle = None
        if rec or lo:
            if self.channel is None:
                raise ValueError(
                    f"T2NavAgent: recognition {cfg.recognition!r} / loops {cfg.loop_mode()!r} "
                    "need the evaluation's OracleChannel (open_oracle; "
                    "t2nav.evaluation.runs.oracles.oracle_episode)"
                )
            self.oracle = AgentOracle(
                self.channel, rec, lo, cfg.recognition_iou, cfg.loops_oracle_fires
            )
        with self.timer.part("goal_graph"):
            self.goal_graph = build_goal_graph(
                goal, self.detector, self.encoder, depth=goal_depth, instance_ids=goal_ids
            )
            self.reid = ReidScorer(cfg.matching.reid)
            self.reid.set_goal(goal.rgb)
        self.navigator = Navigator(
            cfg.navigator_config(),
            cfg.matching,
            self.planner,
            self.occ,
            self.sg,
            self.beliefs,
            self.goal_graph,
            max_steps=wc.max_steps,
            seed=seed,
            timer=self.timer,
            allow_final_guess=cfg.final_guess == "on",
        )
        if self.oracle is not None and self.oracle.recognition:
            self.navigator.score_filter = self.oracle.scores
        self.t = 0
        self._K: tuple | None = None
        encoder = getattr(self.encoder, "name", cfg.encoder.name)
        goal_s = self.timer.totals["goal_graph"]
        self.log = new_log(cfg, encoder, seed, self.goal_graph.to_dict(), goal_s)

    def _intrinsics(self, shape) -> np.ndarray:
        if self._K is None or self._K[0] != shape:
            self._K = (shape, intrinsics_for(shape[0], shape[1], self.world_config.hfov_deg))
        return self._K[1]

    # ------------------------------------------------------------------ step
    def act(self, observation: Observation) -> Action:
        """One action for ``observation``: the seven parts of Figure 2, each timed."""
        truth = self._truth_of(observation, "act")
        part, step = self.timer.part, self.t
        self.timer.new_lap()
        pose = np.asarray(observation.pose, dtype=np.float64)
        K = self._intrinsics(np.shape(observation.depth))
        perceive = self.perceives(step)
        rec = self.oracle if self.oracle is not None and self.oracle.recognition else None
        with part("perception"):
            o = observation
            if perceive:
                ids = truth.instance_ids if truth is not None else None
                dets = self.detector.detect(o.rgb, o.depth, ids)
                goal_det = rec.goal_detection(step, dets) if rec is not None else None
        with part("mapping"):
            if self.navigator.bumped(observation.collided):
                self.occ.mark_collision(pose)
            self.occ.update(observation.depth, pose, K)
        with part("scene_graph"):
            seen = []  # a step without perception observes no object
            if perceive:
                seen = self._update_scene_graph(observation, dets, pose, K, step)
                if rec is not None:
                    rec.note_seen(seen, goal_det)
                focus = self.navigator.verification_view(pose, step)
                if focus is not None:  # honest verification: re-encode the close, framed view
                    self.sg.reencode(focus, observation.rgb, self.encoder)
                    self.sg.nodes[focus].reid = self.reid.score(observation.rgb)
        with part("matching"):
            m = match(
                self.goal_graph,
                self.sg,
                self.occ,
                pose,
                self.navigator.rejected,
                config=self.config.matching,
            )
            if rec is not None:  # the matcher is told which candidate is the goal
                m.scores = rec.scores(m.scores, self.navigator.rejected)
        with part("memory"):
            scores = self._decision_scores(seen, m, step, pose)
            if rec is not None:  # and so is the verifier
                scores = rec.scores(scores, self.navigator.rejected)
        with part("loops"):
            loop = self.update_loops(pose, step)
        with part("decision"):
            d = self.navigator.decide(step, pose, scores, m)
        stage = stage_for(m.overlap, scores, self.config.matching.full_score)
        rec = step_record(
            step,
            pose,
            d,
            stage,
            m.overlap,
            self.navigator.target,
            scores,
            len(self.sg.nodes),
            self.timer.lap_ms(STEP_PARTS),
            loop,
            self.navigator.mode,
        )
        self.log.steps.append(rec)
        if d.verification is not None:
            self.log.verifications.append(d.verification)
        if d.action == Action.STOP:
            self.log.stop_kind = d.stop_kind or "verified"
        self.t += 1
        return d.action

    def perceives(self, step: int) -> bool:
        """Whether step ``step`` runs the detector and updates the scene graph.

        Every ``perception_interval_steps``-th step while exploring (UniGoal updates its scene
        graph every 2 steps), and every step while a candidate is targeted (approach,
        framing and verification judge the current frame).
        """
        n = int(self.config.perception_interval_steps)
        return n <= 1 or step % n == 0 or self.navigator.target is not None

    def _update_scene_graph(self, observation, dets, pose, K, step):
        label = self.goal_graph.label
        return self.sg.update(
            dets,
            observation.depth,
            K,
            pose,
            self.world_config.camera_height_m,
            step,
            rgb=observation.rgb,
            encoder=self.encoder,
            encode_labels=(label,) if label else (),
        )

    def _decision_scores(self, seen, m, step, pose) -> dict[int, float]:
        """Fold this step's views of goal-category candidates into the beliefs (TeRM)."""
        label = self.goal_graph.label
        views = []
        for nid, _ in seen:
            node = self.sg.nodes[nid]
            if node.label == label and nid in m.scores:
                views.append((nid, node.position, node.feature, node.label, m.scores[nid]))
        self.beliefs.update(step, views, camera_xy=pose[:2])  # the camera: TeRM's readings
        return self.beliefs.decision_scores(m.scores)

    def update_loops(self, pose, step: int) -> LoopEvent | None:
        """TSLC in the loop: feed the pose; on a detection blacklist the matched region.

        Returns the logged detection (:class:`t2nav.core.record.LoopEvent`) or None. A no-op
        without TSLC; with ``loops = "oracle"`` the event comes from the channel instead
        (:meth:`t2nav.agent.oracles.AgentOracle.loop`, exploring mode only).
        """
        if self.oracle is not None and self.oracle.loops:
            ev = self.oracle.loop(step, self.navigator.mode, self.log.steps)
            xy = None if ev is None else ev.matched_xy
            conf = None if ev is None else ev.confidence
        elif self.loops is None:
            return None
        else:
            res = self.loops.update(np.asarray(pose, dtype=float), step)
            ev = loop_event(step, res) if res.detected else None
            xy = res.match["position"] if res.detected else None  # unrounded
            conf = float(res.confidence) if res.detected else None
        if ev is None:
            return None
        self.navigator.on_loop(np.asarray(xy, dtype=float), step, conf, ev.matched_step, pose)
        self.log.loop_detections.append(ev)
        return ev

    # ------------------------------------------------------------------ log
    def episode_log(self) -> AgentLog:
        """The typed log of the episode so far (steps, loops, verifications, timings, ...)."""
        if self.log is None:
            raise ValueError("T2NavAgent.episode_log: no episode yet (call reset first)")
        return dataclasses.replace(
            self.log,
            steps=list(self.log.steps),
            loop_detections=list(self.log.loop_detections),
            verifications=list(self.log.verifications),
            timings=self.timer.totals_s(TIMING_PARTS),
            rejected=sorted(int(x) for x in self.navigator.rejected),
            n_encoded=int(self.sg.n_encoded),
            scene_graph=self.sg.snapshot(),
        )
