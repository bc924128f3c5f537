"""The scorer's goal visibility never reaches the agent: same actions with and without it."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from fakes import FakeWorld, fake_episodes

from t2nav.agent.agent import T2NavAgent
from t2nav.agent.config import AgentConfig
from t2nav.agent.episode import run_episode
from t2nav.evaluation.runs.visibility import GoalVisibility


def test_the_wrapper_passes_observations_through_and_counts_every_frame():
    world = FakeWorld()
    wrapped = GoalVisibility(world)
    ep = fake_episodes(1)[0]
    obs = wrapped.reset(ep)
    assert obs.instance_ids is not None and wrapped.goal_pixels == [0]
    for a in (1, 2, 1):
        wrapped.step(a)
    assert wrapped.goal_pixels == [0, 0, 0, 0] and wrapped.frame_pixels == 16
    assert wrapped.agent_position().shape == (3,) and not wrapped.episode_over


def test_the_wrapper_refuses_a_world_without_any_id_image():
    class Blind(FakeWorld):
        score_ids = False

        def __init__(self):
            super().__init__(render_ids=False)
            self.score_ids = False

    with pytest.raises(ValueError, match="no id image for the scorer"):
        GoalVisibility(Blind()).reset(fake_episodes(1)[0])


def test_the_wrapper_needs_the_goal_id():
    ep = fake_episodes(1)[0]
    ep.goal_object_id = None
    with pytest.raises(ValueError, match="goal_object_id"):
        GoalVisibility(FakeWorld()).reset(ep)


def _learned_detector():
    from t2nav.perception.config import DetectorConfig
    from t2nav.perception.detectors import make_detector

    try:
        return make_detector(DetectorConfig("learned"))
    except (ValueError, TypeError) as exc:
        pytest.skip(f"no learned detector weights here ({exc})")


@pytest.mark.parametrize("perception", ["oracle", "learned"])
def test_actions_are_identical_with_and_without_the_scorer(perception):
    if importlib.util.find_spec("miniworld") is None:
        pytest.skip("MiniWorld is not installed (pip install miniworld, or ./setup.sh)")
    if perception == "learned":
        pytest.importorskip("torch")  # before any GL context
    from t2nav.perception.config import DetectorConfig
    from t2nav.worlds.config import WorldConfig
    from t2nav.worlds.episodes import load_split
    from t2nav.worlds.minihouse import MiniHouseWorld

    detector = _learned_detector() if perception == "learned" else None
    render_ids = perception == "oracle"
    wc = WorldConfig(max_steps=50)
    cfg = AgentConfig.ablation("full", detector=DetectorConfig(perception))
    ep = load_split(None, "ci").episodes[0]
    runs = []
    for score in (False, True):
        seen_ids = []
        world = MiniHouseWorld(wc, render_ids=render_ids, score_ids=score)
        env = GoalVisibility(world) if score else world
        try:
            agent = T2NavAgent(cfg, wc, detector=detector)
            cb = lambda t, obs, a: seen_ids.append(obs.instance_ids)  # noqa: B023, E731
            rec = run_episode(env, ep, agent, seed=0, callback=cb)
            runs.append((rec, env))
        finally:
            world.close()
    (plain, _), (scored, env) = runs
    assert scored.actions == plain.actions
    np.testing.assert_array_equal(scored.positions, plain.positions)
    assert [s.target for s in scored.agent.steps] == [s.target for s in plain.agent.steps]
    assert len(env.goal_pixels) == len(scored.positions)
    if perception == "learned":  # the agent never saw an id image, with or without the scorer
        assert all(ids is None for ids in seen_ids)
    else:  # the scorer's id pass is the one the oracle reads
        counts = [int(np.count_nonzero(ids == ep.goal_object_id)) for ids in seen_ids]
        assert counts == env.goal_pixels[: len(counts)]
    with pytest.raises(RuntimeError, match="score_ids=True"):
        MiniHouseWorld(wc).scorer_ids()


def test_ci_lines_carry_the_failure_fields(tmp_path):
    """End to end on the ci split (oracle, 2 short episodes): schema-3 fields on every line."""
    if importlib.util.find_spec("miniworld") is None:
        pytest.skip("MiniWorld is not installed (pip install miniworld, or ./setup.sh)")
    from t2nav.evaluation.metrics.failures import FAILURE_CLASSES
    from t2nav.evaluation.runs.job import build_job
    from t2nav.evaluation.runs.lines import FIELDS, SCHEMA_VERSION
    from t2nav.evaluation.runs.runner import evaluate
    from t2nav.worlds.episodes import load_split

    job = build_job("baseline", "embedded", "ci", perception="oracle",
                    world_overrides={"max_steps": 60})  # fmt: skip
    eps = load_split(None, "ci").episodes[:2]
    lines = evaluate(job, eps, tmp_path / "baseline.jsonl", progress=False)
    assert len(lines) == 2
    for ln in lines:
        assert list(ln) == list(FIELDS) and ln["schema"] == SCHEMA_VERSION == 5
        assert ln["failure"] in FAILURE_CLASSES
        assert 0 <= ln["goal_frames_seen"] <= ln["steps"] + 1
        assert isinstance(ln["goal_reached"], bool)
        assert ln["success_0p2m"] <= ln["success_1m"] and ln["success_0p1m"] <= ln["success_0p2m"]
        if ln["success_1m"]:
            assert ln["failure"] == ln["stop_kind"] and ln["goal_reached"]
        elif not ln["stop_called"]:
            assert ln["failure"] in (
                "budget_spent_seen",
                "budget_spent_unseen",
                "targeted_rejected",
            )
        if ln["failure"] in ("budget_spent_unseen", "never_seen"):
            assert ln["goal_frames_seen"] == 0
