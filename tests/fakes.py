"""Test scaffolding for the evaluation runner: a tiny fake world and a scripted agent.

Nothing here is a result: the fake world is an empty 10 m x 10 m room whose geodesic
distance is the Euclidean one, and the scripted agent walks a seeded random prefix and then
straight to the goal. They exist so that the runner's bookkeeping (resume, crash safety,
determinism across workers, Dask) can be tested without MiniWorld or the real agent.
:class:`NoIdWorld` wraps any world and withholds its id pass (the verification and
reproduce tests). Module-level definitions so that ``spawn`` workers and subprocesses can
import them (``tests/`` is on ``sys.path``: see ``tests/conftest.py``); ``test_fakes.py``
checks the scaffolding itself.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from t2nav.agent.episode import observe, open_truth_channel
from t2nav.core.contracts import Action, WorldGoal, WorldObservation
from t2nav.core.record import MODES, AgentLog, EpisodeRecord, LoopEvent, RunTimings
from t2nav.mapping.occupancy import OccupancyMap


@dataclass
class FakeEpisode:
    episode_id: str
    scene_id: str
    start_position: tuple
    start_yaw: float
    goal_position: tuple
    object_category: str = "chair"
    info: dict = field(default_factory=dict)
    goal_object_id: int = 1


def fake_episodes(n: int = 6, seed: int = 0) -> list[FakeEpisode]:
    """``n`` episodes in two fake scenes, starts and goals drawn with ``seed``."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        start = rng.uniform(-3, 3, size=2)
        goal = rng.uniform(-3, 3, size=2)
        out.append(
            FakeEpisode(
                episode_id=str(i),
                scene_id=f"fake_{'ab'[i % 2]}.json",
                start_position=(float(start[0]), 0.0, float(start[1])),
                start_yaw=float(rng.uniform(-math.pi, math.pi)),
                goal_position=(float(goal[0]), 0.0, float(goal[1])),
                object_category=("chair", "table")[i % 2],
                info={"lookalike": True} if i % 3 == 0 else {},
            )
        )
    return out


class FakeWorld:
    """An empty room: forward 0.25 m, turns 30 deg, geodesic = Euclidean distance in x-z."""

    def __init__(
        self,
        world_config=None,
        step_sleep_s: float = 0.0,
        max_steps: int = 200,
        render_ids: bool = True,
    ):
        self.config = world_config
        self.render_ids = bool(render_ids)
        self.step_sleep_s = float(step_sleep_s)
        self.max_steps = int(max_steps)
        self.closed = False
        self._img = np.zeros((4, 4, 3), np.uint8)
        self.score_ids = True  # the scorer's id pass: the goal (id 1) is never drawn

    def scorer_ids(self) -> np.ndarray:
        return np.zeros((4, 4), np.int32)

    def _obs(self) -> WorldObservation:
        c, s = math.cos(self._yaw0), math.sin(self._yaw0)
        d = self._xz - self._xz0
        pose = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], self._yaw - self._yaw0])
        g = self._goal - self._xz0
        goal_ep = [c * g[0] + s * g[1], -s * g[0] + c * g[1]]
        zeros = np.zeros((4, 4), np.float32)
        ids = zeros.astype(np.int32) if self.render_ids else None
        goal = WorldGoal(self._img, zeros, ids, 79.0)
        return WorldObservation(
            self._img,
            zeros,
            ids,
            pose,
            goal,
            collided=False,
            step=self._steps,
            info={"goal_episode_frame": goal_ep},
        )

    def reset(self, episode) -> WorldObservation:
        self._xz0 = np.array([episode.start_position[0], episode.start_position[2]])
        self._xz = self._xz0.copy()
        self._yaw0 = self._yaw = float(episode.start_yaw)
        self._goal = np.array([episode.goal_position[0], episode.goal_position[2]])
        self._steps = 0
        self._over = False
        return self._obs()

    def step(self, action: int) -> WorldObservation:
        if self._over:
            raise RuntimeError("episode is over")
        if self.step_sleep_s:
            time.sleep(self.step_sleep_s)
        a = Action(int(action))
        if a == Action.MOVE_FORWARD:
            self._xz = self._xz + 0.25 * np.array([math.cos(self._yaw), math.sin(self._yaw)])
        elif a == Action.TURN_LEFT:
            self._yaw += math.radians(30.0)
        elif a == Action.TURN_RIGHT:
            self._yaw -= math.radians(30.0)
        self._steps += 1
        self._over = a == Action.STOP or self._steps >= self.max_steps
        return self._obs()

    @property
    def episode_over(self) -> bool:
        return self._over

    def agent_position(self) -> np.ndarray:
        return np.array([self._xz[0], 0.0, self._xz[1]])

    def geodesic_distance_to_goal(self, position=None) -> float:
        p = self.agent_position() if position is None else np.asarray(position, float)
        return float(np.hypot(p[0] - self._goal[0], p[2] - self._goal[1]))

    def close(self) -> None:
        self.closed = True


def fake_world(world_config, **kwargs) -> FakeWorld:
    """World factory for :class:`t2nav.evaluation.runs.job.EvalJob`."""
    return FakeWorld(world_config, **kwargs)


class ScriptedAgent:
    """A seeded random prefix of 0-6 actions, then turn to the goal, walk, STOP.

    With probability 1/4 (seeded) it stops 0.5 m short, so some episodes fail at 0.1 m and
    1.0 m thresholds differ. It cheats on purpose: it reads the goal from the fake world's
    ``info``, which it gets through a :class:`~t2nav.core.oracle.TruthChannel`
    (``reads_ids = True``), the same way the oracle detector gets the world's truth.
    """

    reads_ids = True

    def __init__(self, agent_config=None, world_config=None):
        self.config = agent_config
        self.truth = None

    def open_truth(self, channel) -> None:
        self.truth = channel

    def _goal(self, observation):
        return self.truth.current(observation.step).info["goal_episode_frame"]

    def reset(self, observation, seed: int = 0) -> None:
        g = self._goal(observation)
        h = int(abs(g[0] * 1000)) % 1000
        self.rng = np.random.default_rng([seed, h])
        self.prefix = list(self.rng.integers(1, 4, size=int(self.rng.integers(0, 7))))
        self.stop_radius = 0.6 if self.rng.random() < 0.25 else 0.13
        self.loops = int(self.rng.integers(0, 3))
        self.n = 0

    def act(self, observation) -> int:
        self.n += 1
        if self.prefix:
            return int(self.prefix.pop(0))
        x, y, th = observation.pose
        g = self._goal(observation)
        dx, dy = g[0] - x, g[1] - y
        if math.hypot(dx, dy) < self.stop_radius:
            return int(Action.STOP)
        err = (math.atan2(dy, dx) - th + math.pi) % (2 * math.pi) - math.pi
        if err > math.radians(15):
            return int(Action.TURN_LEFT)
        if err < -math.radians(15):
            return int(Action.TURN_RIGHT)
        return int(Action.MOVE_FORWARD)

    def episode_log(self) -> AgentLog:
        loops = [LoopEvent(10 * (i + 1), i, (0.0, 0.0), 0.9, 0.1) for i in range(self.loops)]
        return AgentLog(config={}, seed=0, goal_graph={}, loop_detections=loops)


def scripted_agent(agent_config, world_config) -> ScriptedAgent:
    """Agent factory for :class:`t2nav.evaluation.runs.job.EvalJob`."""
    return ScriptedAgent(agent_config, world_config)


def scripted_run_episode(world, episode, agent, seed: int = 0, callback=None) -> EpisodeRecord:
    """The plain observe-act loop (stands in for t2nav.agent.episode.run_episode), with the
    same division of each world frame into the agent's observation and the truth channel,
    and its ``callback`` after each act."""
    channel = open_truth_channel(agent)
    frame = world.reset(episode)
    agent.reset(observe(frame, channel), seed=seed)
    positions = [world.agent_position()]
    actions = []
    while not world.episode_over:
        a = agent.act(observe(frame, channel))
        if callback is not None:
            callback(len(actions), frame, a)
        frame = world.step(a)
        actions.append(int(a))
        positions.append(world.agent_position())
    timings = RunTimings(world_s=0.0, agent_s=0.0, reset_s=0.0, steps=len(actions),
                         steps_per_s=None)  # fmt: skip
    return EpisodeRecord(str(episode.episode_id), actions, np.array(positions),
                         agent.episode_log(), timings)  # fmt: skip


def fake_job(tmp_log_dir=None, seed: int = 0, **world_kwargs):
    """An :class:`EvalJob` on the fake world with the scripted agent."""
    from t2nav.agent.config import AgentConfig
    from t2nav.evaluation.runs.job import EvalJob
    from t2nav.worlds.config import WorldConfig

    return EvalJob(
        config="full",
        agent_config=AgentConfig(),
        world_config=WorldConfig(),
        split="fake",
        seed=seed,
        world_factory=fake_world,
        world_kwargs=world_kwargs,
        agent_factory=scripted_agent,
        episode_fn=scripted_run_episode,
        log_dir=tmp_log_dir,
    )


def toy_world(world_config, render_ids: bool = True):
    """World factory: the agent package's two-room ray-cast test world (not a benchmark)."""
    from t2nav.worlds.toy import two_room_world

    assert render_ids, "the toy world always renders its id pass: oracle perception only"
    return two_room_world(world_config)[0]


def toy_episodes() -> list:
    """The toy world's episodes, with the ``scene_id`` the runner keys lines by."""
    from t2nav.worlds.toy import two_room_world

    eps = two_room_world()[1]
    for ep in eps:
        ep.scene_id = "toy_two_rooms"
    return eps


class NoIdWorld:
    """The toy world with its id pass and category table withheld (``render_ids=False``)."""

    def __init__(self, world) -> None:
        self.world = world

    def _strip(self, obs):
        goal = dataclasses.replace(obs.goal, instance_ids=None)
        return dataclasses.replace(obs, instance_ids=None, categories={}, goal=goal)

    def reset(self, episode):
        return self._strip(self.world.reset(episode))

    def step(self, action):
        return self._strip(self.world.step(action))

    def __getattr__(self, name):
        return getattr(self.world, name)


def room_with_two_openings():
    """A 4 m x 4 m known room centred at the origin, walls with openings east and west."""
    occ = OccupancyMap(cell_m=0.05, size_m=10.0)
    r0, c0 = occ.to_cell((-2.0, -2.0))
    r1, c1 = occ.to_cell((2.0, 2.0))
    occ.explored[r0 : r1 + 1, c0 : c1 + 1] = True
    occ.free_seen[r0 : r1 + 1, c0 : c1 + 1] = True
    occ.obstacle[r0, c0 : c1 + 1] = occ.obstacle[r1, c0 : c1 + 1] = True
    occ.obstacle[r0 : r1 + 1, c0] = occ.obstacle[r0 : r1 + 1, c1] = True
    # openings of 1 m in the east and west walls, centred at y = 0
    ro0, _ = occ.to_cell((0.0, -0.5))
    ro1, _ = occ.to_cell((0.0, 0.5))
    occ.obstacle[ro0 : ro1 + 1, c0] = False
    occ.obstacle[ro0 : ro1 + 1, c1] = False
    return occ


#: Neutral values of every result-line field, for tests that build lines by hand.
LINE_DEFAULTS = {
    "episode_id": "0",
    "scene_id": "house",
    "object_category": "chair",
    "split": "val",
    "config": "baseline",
    "perception": "oracle",
    "recognition": "detector",
    "loops": "off",
    "config_hash": "h",
    "seed": 0,
    "success_1m": False,
    "spl_1m": 0.0,
    "success_0p2m": False,
    "spl_0p2m": 0.0,
    "success_0p1m": False,
    "spl_0p1m": 0.0,
    "distance_to_goal_m": 0.5,
    "path_length_m": 3.0,
    "d0_m": 2.0,
    "steps": 20,
    "stop_called": True,
    "stop_kind": "verified",
    "failure": "stopped_elsewhere",
    "goal_frames_seen": 0,
    "goal_reached": False,
    "loop_detections": 0,
    "loop_detections_true": 0,
    "loop_true_events": 0,
    "loop_events_detected": 0,
    "loop_true_events_exploring": 0,
    "loop_events_detected_exploring": 0,
    "loop_detections_true_strict": 0,
    "loop_true_events_by_mode": {m: 0 for m in MODES},
    "redundant_share_30": None,
    "revisit_steps_exploring": None,
    "area_seen_m2_at": None,
    "new_area_per_m": None,
    "coverage_curve_m2": None,
    "loop_detections_previous": 0,
    "loop_detections_zero": 0,
    "distractors": 1,
    "lookalike": False,
    "data_hash": "",
    "git_commit": None,
    "tree_clean": None,
    "wall_time_s": 1.0,
    "versions": {},
}


def fake_line(**fields):
    """A result line with :data:`LINE_DEFAULTS` where ``fields`` says nothing.

    A success (``success_1m`` true) defaults to failure class ``verified``.
    """
    from t2nav.evaluation.runs.lines import make_line

    values = {**LINE_DEFAULTS, **fields}
    if "failure" not in fields and values["success_1m"]:
        values["failure"] = "verified"
    return make_line(**values)


def house_lines(cfg, succ, houses, perception="learned"):
    """Lines of configuration ``cfg``: episode i succeeds when ``succ[i]`` (SPL 0.5), in house
    ``houses[i]``."""
    return [
        fake_line(
            episode_id=str(i),
            scene_id=h,
            split="val",
            config=cfg,
            perception=perception,
            config_hash="h" + cfg,
            success_1m=bool(s),
            spl_1m=0.5 * s,
        )
        for i, (s, h) in enumerate(zip(succ, houses))
    ]


def corridor(west_m: float, east_m: float) -> OccupancyMap:
    """A known corridor 1.2 m wide along x from ``-west_m`` to ``east_m`` (walls at y = +-0.6),
    unknown beyond both ends: its frontiers are the two ends."""
    occ = OccupancyMap(cell_m=0.05, size_m=30.0)
    r0, c0 = occ.to_cell((-west_m, -0.6))
    r1, c1 = occ.to_cell((east_m - 0.01, 0.6))
    occ.explored[r0 : r1 + 1, c0 : c1 + 1] = True
    occ.free_seen[r0 : r1 + 1, c0 : c1 + 1] = True
    occ.obstacle[r0, c0 : c1 + 1] = occ.obstacle[r1, c0 : c1 + 1] = True
    return occ
