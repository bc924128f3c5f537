"""End to end: the agent in the toy ray-cast world (always) and on the ci split (MiniWorld)."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest

from t2nav.agent import ABLATIONS, Agent, AgentConfig, T2NavAgent, run_episode
from t2nav.agent.episode import observe, open_truth_channel
from t2nav.agent.log import STEP_PARTS
from t2nav.core.record import EpisodeRecord
from t2nav.evaluation.metrics import episode as M
from t2nav.graphs.config import MatchingConfig
from t2nav.perception.config import EncoderConfig
from t2nav.worlds.toy import two_room_world

#: Toy agents run without torch: the histogram encoder and no Lite0 re-identification.
TORCH_FREE = MatchingConfig(reid="off")


def agent(name="full", **kw):
    world, eps = two_room_world(**kw)
    return (
        T2NavAgent(
            AgentConfig.ablation(name, encoder=EncoderConfig("histogram"), matching=TORCH_FREE),
            world.config,
        ),
        world,
        eps,
    )


def test_protocol_and_success_in_toy_world():
    ag, world, eps = agent("full")
    assert isinstance(ag, Agent)
    out = run_episode(world, eps[0], ag, seed=0)
    assert isinstance(out, EpisodeRecord)
    assert out.stopped and out.actions[-1] == 0
    assert len(out.positions) == len(out.actions) + 1
    d = world.geodesic_distance_to_goal()
    assert d < 1.0
    pos = out.positions
    m = M.episode_metrics(pos, out.stopped, d, world.geodesic_distance_to_goal(pos[0]))
    assert m["success_1m"] == 1.0 and 0.0 < m["spl_1m"] <= 1.0
    log = out.agent
    doc = json.loads(json.dumps(out.to_dict()))  # JSON-serialisable
    assert EpisodeRecord.from_dict(doc).to_dict() == doc  # and read back exactly
    step = doc["agent"]["steps"][-1]
    for key in ("pose", "action", "stage", "subgoal", "beliefs", "target", "ms"):
        assert key in step
    ms = log.steps[-1].ms  # per-part ms this step, the parts of Figure 2
    assert tuple(ms) == STEP_PARTS and len(ms) == 7 and all(v >= 0 for v in ms.values())
    assert set(log.timings) >= {"perception", "mapping", "planning", "loops", "memory"}
    assert out.timings.steps == len(out.actions) == log.n_steps


@pytest.mark.parametrize("name", ABLATIONS)
def test_every_ablation_runs_the_same_code_path(name):
    ag, world, eps = agent(name)
    out = run_episode(world, eps[1], ag, seed=0)
    cfg = out.agent.config
    assert cfg["use_term"] == (name in ("term", "full"))
    assert cfg["use_tslc"] == (name in ("tslc", "full"))
    assert out.stopped and world.geodesic_distance_to_goal() < 1.0


def test_deterministic_given_seed_and_config():
    a1, w1, e1 = agent("full")
    a2, w2, e2 = agent("full")
    o1 = run_episode(w1, e1[0], a1, seed=3)
    o2 = run_episode(w2, e2[0], a2, seed=3)
    assert o1.actions == o2.actions
    assert np.array_equal(o1.positions, o2.positions)


def test_permuting_world_ids_gives_identical_actions():
    perm = {1: 41, 2: 7, 3: 300, 4: 12, 5: 2}
    a1, w1, e1 = agent("full")
    a2, w2, e2 = agent("full", permute_ids=perm)
    o1 = run_episode(w1, e1[0], a1, seed=0)
    o2 = run_episode(w2, e2[0], a2, seed=0)
    assert o1.actions == o2.actions
    assert o1.agent.steps[-1].beliefs == o2.agent.steps[-1].beliefs
    # and no world id appears in what the agent logged about its scene graph
    nodes = o2.agent.scene_graph["nodes"]
    assert sorted(n["id"] for n in nodes) == list(range(len(nodes)))


def test_reset_needs_the_category_table():
    ag, world, eps = agent("baseline")
    channel = open_truth_channel(ag)
    frame = world.reset(eps[0])
    frame.categories = {}
    with pytest.raises(ValueError, match="the truth's categories"):
        ag.reset(observe(frame, channel))


def test_the_oracle_agent_takes_truth_from_its_channel_only():
    ag, world, eps = agent("baseline")
    frame = world.reset(eps[0])
    with pytest.raises(ValueError, match="expected the agent's Observation"):
        ag.reset(frame)  # a world frame (truth included) is refused
    with pytest.raises(ValueError, match="no TruthChannel is open"):
        ag.reset(observe(frame, None))
    channel = open_truth_channel(ag)
    assert ag.truth is channel
    obs = observe(frame, channel)
    channel.step = 3  # truth of another step
    with pytest.raises(ValueError, match="no truth for step 0"):
        ag.reset(obs)
    obs = observe(frame, channel)
    ag.reset(obs)
    assert ag.detector._cat == {k: v for k, v in frame.categories.items() if k != 0}


def test_ci_episodes_in_minihouse():
    if importlib.util.find_spec("miniworld") is None:  # importing it here would pick a display
        pytest.skip("MiniWorld is not installed (pip install miniworld, or ./setup.sh)")
    pytest.importorskip("torch")
    from t2nav.worlds.config import WorldConfig
    from t2nav.worlds.episodes import load_split
    from t2nav.worlds.minihouse import MiniHouseWorld

    ds = load_split(None, "ci")
    wc = WorldConfig(max_steps=200)
    world = MiniHouseWorld(wc)
    cfg = AgentConfig.ablation("full")
    rows = []
    try:
        for ep in ds.episodes[:2]:
            out = run_episode(world, ep, T2NavAgent(cfg, wc), seed=0)
            pos = out.positions
            d0 = world.geodesic_distance_to_goal(pos[0])
            d = world.geodesic_distance_to_goal(pos[-1])
            m = M.episode_metrics(pos, out.stopped, d, d0)
            assert np.isfinite(d0) and d0 > 0
            assert 0.0 <= m["spl_1m"] <= m["success_1m"] <= 1.0
            json.dumps(out.to_dict())
            rows.append(m)
    finally:
        world.close()
    s = M.summarize(rows)
    assert s["episodes"] == 2 and "success_1m" in s and "spl_1m" in s


def test_learned_perception_episode_without_the_id_pass():
    if importlib.util.find_spec("miniworld") is None:
        pytest.skip("MiniWorld is not installed (pip install miniworld, or ./setup.sh)")
    torch = pytest.importorskip("torch")  # before any GL context
    from t2nav.perception.config import DetectorConfig
    from t2nav.perception.detectors import make_detector
    from t2nav.worlds.config import WorldConfig
    from t2nav.worlds.episodes import load_split
    from t2nav.worlds.minihouse import MiniHouseWorld

    try:
        detector = make_detector(DetectorConfig("learned"))
    except (ValueError, TypeError) as exc:
        pytest.skip(f"no learned detector weights here ({exc})")
    assert torch is not None
    seen = []

    class Spy:
        reads_ids = False

        def detect(self, rgb, depth, instance_ids):
            seen.append(instance_ids)
            return detector.detect(rgb, depth, instance_ids)

    wc = WorldConfig(max_steps=60)
    world = MiniHouseWorld(wc, render_ids=False)
    try:
        ep = load_split(None, "ci").episodes[0]
        cfg = AgentConfig.ablation(
            "full", detector=DetectorConfig("learned"), perception_interval_steps=1
        )
        frames = []
        cb = lambda t, obs, a: frames.append((obs.instance_ids, obs.goal.instance_ids))  # noqa: E731
        out = run_episode(world, ep, T2NavAgent(cfg, wc, detector=Spy()), seed=0, callback=cb)
    finally:
        world.close()
    assert out.agent.perception == "learned" and out.agent.stop_kind in (
        "verified",
        "final_guess",
        "none",
    )
    assert len(seen) == len(out.actions) + 1 and all(ids is None for ids in seen)
    assert frames and all(a is None and b is None for a, b in frames)  # the world rendered none


class _Counting:
    """An oracle detector that records the steps at which it is called."""

    def __init__(self, agent_ref):
        from t2nav.perception.detectors import OracleDetector

        self.inner, self.agent_ref, self.steps = OracleDetector(), agent_ref, []

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def detect(self, rgb, depth=None, instance_ids=None):
        self.steps.append(self.agent_ref[0].t)
        return self.inner.detect(rgb, depth, instance_ids)


@pytest.mark.parametrize("interval", [1, 2, 3])
def test_perception_interval_skips_only_exploration_steps(interval):
    from t2nav.perception.detectors import OracleDetector

    world, eps = two_room_world()
    cfg = AgentConfig.ablation(
        "full",
        encoder=EncoderConfig("histogram"),
        matching=TORCH_FREE,
        perception_interval_steps=interval,
    )
    ref: list = []
    det = _Counting(ref)
    ag = T2NavAgent(cfg, world.config, detector=OracleDetector())
    ag.detector, ag.reads_ids = det, True  # keep the oracle's id path, count its calls
    ref.append(ag)
    out = run_episode(world, eps[0], ag, seed=0)
    targeted = {s.t for s in out.agent.steps if s.target is not None}
    called = set(det.steps) - {0}  # the goal image is detected at reset (t = 0)
    n = len(out.actions)
    # a step perceives when t % interval == 0 or a candidate was targeted before it
    for t in range(n):
        expect = t % interval == 0 or (t - 1) in targeted
        assert (t in called) == expect or t == 0, (t, interval)
    if interval == 1:
        assert called | {0} == set(range(n))
    else:
        assert len(called) < n
    assert out.stopped and world.geodesic_distance_to_goal() < 1.0
