"""Truth out of the agent's reach: the agent's observation type has no field for world truth,
the episode loop divides each world frame into the agent's observation and the truth, and
only an agent whose detector reads ids gets the truth, through its channel.

The agents are built the way the evaluation builds them (:func:`build_job`, ``make_world``,
:func:`play`), on the toy world with sentinels in everything that is truth. Afterwards every
object the agent holds is searched for them (:func:`leaks`), and every holder of the sentinels
is listed from their side (:func:`other_holders`, which also sees module globals and class
attributes). The oracle agent's run is the positive control: both searches find its channel."""

from __future__ import annotations

import dataclasses
import gc
import importlib.util
import types
from collections.abc import Iterator

import numpy as np
import pytest
from fakes import toy_episodes

from t2nav.core.contracts import (
    GoalImage,
    Observation,
    Truth,
    WorldGoal,
    WorldObservation,
    split_observation,
)
from t2nav.core.oracle import TruthChannel
from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.runs.episode import play, result_line
from t2nav.evaluation.runs.job import build_job
from t2nav.perception.config import LEARNED_WEIGHTS
from t2nav.worlds.toy import two_room_world


class _Sentinel:
    """An object that only the world's ``info`` holds."""


SENTINEL = _Sentinel()
PREFIX = "truth-sentinel-"


class SentinelWorld:
    """The toy world with sentinels in its truth: category names, ``info``, and a record of
    every id pass and goal depth it hands out. It renders its id pass whatever the
    perception (the worst case: a world that never withholds truth)."""

    def __init__(self, world) -> None:
        self.world = world
        self.table = {k: PREFIX + v for k, v in world.categories().items()}
        self.info = {"sentinel": SENTINEL}
        self.frames: list[WorldObservation] = []

    def _mark(self, frame: WorldObservation) -> WorldObservation:
        frame = dataclasses.replace(frame, categories=self.table, info=self.info)
        self.frames.append(frame)
        return frame

    @property
    def arrays(self) -> list[np.ndarray]:
        """Every id pass and goal depth handed out (frames' and goal images')."""
        out = []
        for f in self.frames:
            out += [a for a in (f.instance_ids, f.goal.instance_ids, f.goal.depth) if a is not None]
        return out

    def reset(self, episode):
        return self._mark(self.world.reset(episode))

    def step(self, action):
        return self._mark(self.world.step(action))

    @property
    def episode_over(self) -> bool:
        return self.world.episode_over

    def __getattr__(self, name):
        if name == "world":
            raise AttributeError(name)
        return getattr(self.world, name)


def sentinel_world(world_config, render_ids: bool = True) -> SentinelWorld:
    """World factory of the jobs below (``render_ids`` ignored on purpose)."""
    return SentinelWorld(two_room_world(world_config)[0])


_SKIP = (types.ModuleType, type, types.BuiltinFunctionType, types.CodeType, types.FrameType)


def reachable(root) -> Iterator[object]:
    """Every object reachable from ``root`` through attributes, containers, bound methods
    and closures (not through modules, classes or a function's globals)."""
    leaves: tuple = (np.ndarray, str, bytes, int, float)
    if _has("torch"):
        leaves += (importlib.import_module("torch").Tensor,)
    seen: set[int] = set()
    stack = [root]
    while stack:
        o = stack.pop()
        if id(o) in seen or isinstance(o, _SKIP):
            continue
        seen.add(id(o))
        yield o
        if isinstance(o, leaves):
            continue
        if isinstance(o, types.FunctionType):
            stack.extend(c.cell_contents for c in (o.__closure__ or ()) if _filled(c))
            continue
        if isinstance(o, dict) and "__builtins__" in o:  # a module's namespace
            continue
        stack.extend(gc.get_referents(o))


def _filled(cell) -> bool:
    try:
        return cell.cell_contents is not cell
    except ValueError:  # an empty cell
        return False


def _has(name: str) -> bool:
    return importlib.util.find_spec(name) is not None


def leaks(agent, world: SentinelWorld) -> list[str]:
    """What of ``world``'s truth ``agent`` holds (an empty list: nothing)."""
    found = []
    for o in reachable(agent):
        if o is SENTINEL or o is world.info or o is world.table:
            found.append(f"{type(o).__name__} of the world's truth")
        elif isinstance(o, (Truth, TruthChannel, WorldObservation, WorldGoal)):
            found.append(type(o).__name__)
        elif isinstance(o, str) and o.startswith(PREFIX):
            found.append(f"category name {o!r}")
        elif isinstance(o, np.ndarray) and o.size:
            if any(np.may_share_memory(o, a) for a in world.arrays):
                found.append(f"array {o.shape} {o.dtype} of the world's truth")
    return found


def other_holders(world: SentinelWorld) -> list[str]:
    """Who, besides the world and its frames, holds the world's sentinel table, ``info`` or
    sentinel object: a search from the referents' side, which also sees module globals and
    class attributes that :func:`reachable` does not walk."""
    gc.collect()
    own = [world, world.__dict__, world.info, *world.frames]
    own += [f.__dict__ for f in world.frames]
    targets = (world.table, world.info, SENTINEL)
    allowed = {id(o) for o in own} | {id(own), id(targets), id(globals())}
    out = []
    for target in targets:
        for r in gc.get_referrers(target):
            if id(r) not in allowed and not isinstance(r, types.FrameType):
                out.append(f"{type(r).__name__} holds {type(target).__name__}")
    return out


def test_the_agent_observation_has_no_field_for_truth():
    assert {f.name for f in dataclasses.fields(Observation)} == {
        "rgb",
        "depth",
        "pose",
        "goal",
        "collided",
        "step",
    }
    assert {f.name for f in dataclasses.fields(GoalImage)} == {"rgb", "hfov_deg"}
    rgb, depth = np.zeros((4, 5, 3), np.uint8), np.ones((4, 5), np.float32)
    ids, gids, gdepth = np.full((4, 5), 7, np.int32), np.full((2, 3), 8, np.int32), np.ones((2, 3))
    goal = WorldGoal(np.zeros((2, 3, 3), np.uint8), gdepth, gids, 70.0)
    frame = WorldObservation(rgb, depth, ids, np.zeros(3), goal, True, 4, {7: "chair"}, {"k": 1})
    obs, truth = split_observation(frame)
    assert obs.rgb is rgb and obs.depth is depth and obs.goal.rgb is goal.rgb
    assert (obs.collided, obs.step, obs.goal.hfov_deg) == (True, 4, 70.0)
    assert truth.instance_ids is ids and truth.goal_ids is gids and truth.goal_depth is gdepth
    assert truth.categories == {7: "chair"} and truth.info == {"k": 1}
    with pytest.raises(ValueError, match="got Observation"):
        split_observation(obs)


needs_learned = pytest.mark.skipif(
    not _has("torch") or not (DATA_DIR / LEARNED_WEIGHTS).is_file(),
    reason="needs torch and the shipped learned detector",
)


def _job(config: str, perception: str):
    job = build_job(config, "embedded", "ci", 0, {"max_steps": 30}, perception=perception)
    return dataclasses.replace(job, world_factory=sentinel_world)


def _run(config: str, perception: str):
    job = _job(config, perception)
    world = job.make_world()  # wrapped for the scorer, as the evaluation runs it
    ep = toy_episodes()[0]
    agent, record, wall = play(job, world, ep)
    line = result_line(job, world, ep, record, wall)
    return agent, world.world, line


@needs_learned
def test_a_learned_agent_built_like_the_evaluations_holds_no_truth():
    agent, world, line = _run("full", "learned")
    assert agent.reads_ids is False and agent.truth is None and agent.oracle is None
    assert line["perception"] == "learned" and line["steps"] > 0
    assert len(world.frames) == line["steps"] + 1  # the world handed out its truth each step
    assert len(world.arrays) == 3 * len(world.frames)
    assert leaks(agent, world) == []
    assert other_holders(world) == []
    with pytest.raises(ValueError, match="does not read ids"):
        agent.open_truth(TruthChannel())


@needs_learned
def test_the_recognition_oracle_gives_a_learned_agent_goal_masks_not_truth():
    agent, world, line = _run("full+rec_oracle", "learned")
    assert line["recognition"] == "oracle" and agent.truth is None
    assert agent.channel is not None and agent.channel.goal_mask is not None
    assert leaks(agent, world) == [] and other_holders(world) == []


@pytest.mark.skipif(
    not _has("torch"), reason="the default crop encoder (EfficientNet-Lite0) needs torch"
)
def test_the_oracle_agent_gets_the_truth_through_its_channel():
    agent, world, line = _run("full", "oracle")
    assert agent.reads_ids is True and isinstance(agent.truth, TruthChannel)
    truth = agent.truth.truth
    assert truth.categories is world.table and truth.info is world.info
    # the id pass of the last frame the agent acted on (the frame after its last action
    # goes to the scorer only)
    assert truth.instance_ids is world.frames[-2].instance_ids
    assert agent.detector._cat == {k: v for k, v in world.table.items() if k != 0}
    assert agent.goal_graph.label.startswith(PREFIX)  # the goal graph read the sentinel table
    assert other_holders(world)  # the channel's Truth holds them
    found = leaks(agent, world)  # the search finds what the channel holds
    assert "TruthChannel" in found and "Truth" in found
    assert any(f.startswith("array") for f in found)
    assert any(f.startswith("category name") for f in found)
