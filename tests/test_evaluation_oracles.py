"""Component oracles (issue 18): the labelled axes, the channel only they open, and that the
kit's own configurations neither receive it nor act differently because it exists."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from fakes import toy_episodes

from t2nav.agent import AgentConfig, T2NavAgent, run_episode
from t2nav.agent.config import config_name, parse_config_name
from t2nav.agent.oracles import AgentOracle, best_iou
from t2nav.core.contracts import Observation
from t2nav.core.oracle import OracleChannel
from t2nav.core.record import MODES, StepRecord
from t2nav.evaluation.reporting.headroom import HEADROOM_CONFIGS, failure_breakdown
from t2nav.evaluation.runs.job import build_job
from t2nav.evaluation.runs.lines import config_hash
from t2nav.evaluation.runs.oracles import OnlineRevisits, OracleWorld, oracle_episode
from t2nav.perception.config import EncoderConfig
from t2nav.topology.revisits import true_revisits
from t2nav.worlds.toy import two_room_world

HIST = EncoderConfig("histogram")


def test_names_carry_the_axes_and_the_table_ii_configs_keep_their_hashes():
    assert parse_config_name("full+rec_oracle+loops_oracle") == (
        "full",
        {"recognition": "oracle", "loops": "oracle"},
    )
    assert config_name("baseline", "oracle", None) == "baseline+rec_oracle"
    assert len(HEADROOM_CONFIGS) == 8 and len(set(HEADROOM_CONFIGS)) == 8
    for bad in ("full+rec_oracle+rec_oracle", "full+oracle", "nope+rec_oracle"):
        with pytest.raises(ValueError, match="full|nope"):
            parse_config_name(bad)
    for name in ("baseline", "term", "tslc", "full"):
        c = AgentConfig.ablation(name)
        assert c.recognition == "detector"
        assert c.loop_mode() == ("tslc" if c.use_tslc else "off")
        assert "recognition" not in c.canonical_view(rule=1) and "loops" not in c.canonical_view(
            rule=1
        )
    full = AgentConfig.ablation("full")
    assert config_hash(AgentConfig.ablation("full", loops="tslc")) == config_hash(full)
    assert config_hash(AgentConfig.ablation("full+loops_oracle")) != config_hash(full)
    assert AgentConfig.ablation("full+rec_oracle").canonical_view(rule=1)["recognition"] == "oracle"
    with pytest.raises(ValueError, match="contradicts"):
        AgentConfig(use_tslc=False, loops="tslc")
    with pytest.raises(ValueError, match="recognition"):
        AgentConfig(recognition="perfect")


def test_jobs_open_the_channel_only_for_an_oracle_axis():
    plain = build_job("full", "embedded", "ci", perception="learned")
    assert plain.episode_fn is run_episode and not plain.render_ids
    assert (plain.recognition, plain.loops) == ("detector", "tslc")
    rec = build_job("baseline+rec_oracle", "embedded", "ci", perception="learned")
    assert rec.episode_fn is oracle_episode and rec.render_ids  # the mask needs the id pass
    assert (rec.recognition, rec.loops) == ("oracle", "off")
    loops = build_job("baseline+loops_oracle", "embedded", "ci", perception="learned")
    assert loops.episode_fn is oracle_episode and not loops.render_ids
    agent = T2NavAgent(AgentConfig.ablation("full", encoder=HIST))
    with pytest.raises(ValueError, match="takes no oracle channel"):
        agent.open_oracle(OracleChannel(carries_goal=True))
    world, eps = two_room_world()
    with pytest.raises(ValueError, match="takes no oracle channel"):
        oracle_episode(world, eps[0], agent)
    assert agent.channel is None
    lonely = T2NavAgent(AgentConfig.ablation("full+rec_oracle", encoder=HIST), world.config)
    with pytest.raises(ValueError, match="OracleChannel"):
        run_episode(world, eps[0], lonely)  # an oracle axis without the channel: refused


def test_best_iou_and_the_truth_scores():
    goal = np.zeros((4, 4), bool)
    goal[:2, :2] = True
    a, b = np.zeros((4, 4), bool), np.zeros((4, 4), bool)
    a[:2, :1] = True  # IoU 2/4
    b[:2, :2] = True
    b[2, 0] = True  # IoU 4/5
    assert best_iou([a, b], goal) == (1, pytest.approx(0.8))
    assert best_iou([a], np.zeros((4, 4), bool)) == (None, 0.0)
    with pytest.raises(ValueError, match="shape"):
        best_iou([np.zeros((2, 2), bool)], goal)
    oracle = AgentOracle(OracleChannel(carries_goal=True), True, False, 0.5)
    oracle.goal_nodes = {3}
    assert oracle.scores({1: 0.9, 3: 0.2}) == {1: 0.0, 3: 1.0}
    assert oracle.scores({1: 0.9}) == {1: 0.0, 3: 1.0}  # told even when mislabelled
    assert oracle.scores({1: 0.9}, exclude={3}) == {1: 0.0}
    with pytest.raises(ValueError, match="no revisits"):
        AgentOracle(OracleChannel(carries_goal=True), True, True, 0.5)


def _steps(n):
    return [
        StepRecord(t, (0.1 * t, 0.0, 0.0), 1, "none", 0.0, None, None, {}, 0, {}) for t in range(n)
    ]


def test_loop_oracle_fires_once_per_event_and_only_while_exploring():
    ch = OracleChannel(carries_revisits=True)
    oracle = AgentOracle(ch, False, True, 0.5)
    steps = _steps(50)
    fired = []
    plan = {40: (40, 2), 41: (41, 3), 42: (42, 3), 45: (45, 5), 46: (46, 5), 47: (47, 5)}
    modes = {45: "approaching"}  # the second event begins while approaching a candidate
    for t in range(40, 49):
        ch.step, ch.revisit = t, plan.get(t)
        ev = oracle.loop(t, modes.get(t, "exploring"), steps[:t])
        if ev is not None:
            fired.append((ev.t, ev.matched_step, ev.matched_xy))
    assert fired == [(40, 2, (pytest.approx(0.2), 0.0)), (46, 5, (pytest.approx(0.5), 0.0))]
    ch.step = 7
    with pytest.raises(ValueError, match="fill it before every act"):
        oracle.loop(8, "exploring", steps)


def test_online_revisits_are_the_offline_ones():
    rng = np.random.default_rng(1)
    for _ in range(5):
        yaw = np.cumsum(rng.normal(0, 0.6, 250))
        xz = np.cumsum(0.25 * np.c_[np.cos(yaw), np.sin(yaw)], axis=0)
        online = OnlineRevisits()
        got = [online.add(p) for p in xz]
        want = true_revisits(xz)
        assert np.array_equal([g is not None for g in got], want)
        for t, g in enumerate(got):
            if g is not None:  # the revisited place: earlier, near, after an excursion
                s = g[1]
                assert g[0] == t and s <= t - 30 and np.hypot(*(xz[t] - xz[s])) <= 1.0
                assert (np.hypot(*(xz[s:t] - xz[s]).T) > 2.0).any()


class _Recorder(T2NavAgent):
    """The agent, keeping the type of every observation it was given."""

    def act(self, observation):
        self.seen = getattr(self, "seen", [])
        self.seen.append(type(observation))
        return super().act(observation)


def test_recognition_oracle_stops_only_at_the_goal_in_the_toy_world():
    world, _ = two_room_world()
    eps = toy_episodes()
    for ep in eps[:2]:
        cfg = AgentConfig.ablation("baseline+rec_oracle", encoder=HIST)
        cfg = cfg.with_values({"matching.reid": "off"})  # torch-free (Python 3.9 core suite)
        agent = T2NavAgent(cfg, world.config)
        rec = oracle_episode(world, ep, agent)
        assert agent.oracle is not None and agent.oracle.goal_nodes
        accepted = [v for v in rec.agent.verifications if v.accepted]
        assert accepted and all(v.node in agent.oracle.goal_nodes for v in accepted)
        assert all(
            v.accepted == (v.node in agent.oracle.goal_nodes) for v in rec.agent.verifications
        )
        assert world.geodesic_distance_to_goal() < 1.0
        assert {s.mode for s in rec.agent.steps} <= set(MODES)
        assert rec.agent.config["recognition"] == "oracle"


def test_failure_breakdown_reads_the_field_when_present():
    assert failure_breakdown([{"x": 1}]) == "–"
    lines = [{"failure": "verified"}, {"failure": "never_seen"}, {"failure": "verified"}]
    assert failure_breakdown(lines) == "verified 2, never_seen 1"


needs_minihouse = pytest.mark.skipif(
    importlib.util.find_spec("miniworld") is None or importlib.util.find_spec("torch") is None,
    reason="needs MiniWorld and torch (learned perception)",
)


@needs_minihouse
def test_learned_agent_sees_no_ids_and_acts_the_same_with_the_id_pass_rendered():
    """The recognition oracle's id pass under learned perception changes nothing the agent
    sees: a detector-recognition agent acts identically, and no frame carries ids."""
    from t2nav.evaluation.runs import datasets

    ep = datasets.load_dataset("embedded", "ci", None).episodes[0]
    job = build_job("baseline", "embedded", "ci", 0, {"max_steps": 60}, perception="learned")
    plain_world = job.make_world()  # render_ids False
    agent = _Recorder(job.agent_config, job.world_config)
    a = run_episode(plain_world, ep, agent)
    rec_job = build_job(
        "baseline+rec_oracle", "embedded", "ci", 0, {"max_steps": 60}, perception="learned"
    )
    ids_world = rec_job.make_world()  # render_ids True
    channel = OracleChannel()  # carries nothing: the frames keep their id pass (the truth)
    b_agent = _Recorder(job.agent_config, job.world_config)
    b = run_episode(OracleWorld(ids_world, channel, ep.goal_object_id), ep, b_agent)
    assert a.actions == b.actions and np.array_equal(a.positions, b.positions)
    assert b_agent.channel is None
    o_agent = _Recorder(rec_job.agent_config, rec_job.world_config)
    rec_job.episode_fn(rec_job.make_world(), ep, o_agent)
    assert o_agent.seen and set(o_agent.seen) == {Observation}  # no field for ids
    assert o_agent.truth is None and b_agent.truth is None  # no truth channel either
    assert o_agent.channel is not None and o_agent.channel.goal_mask is not None
