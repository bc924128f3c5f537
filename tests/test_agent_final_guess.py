"""The final-guess switch: ``AgentConfig.final_guess`` on / off, end to end in the toy world."""

from __future__ import annotations

import pytest

from t2nav.agent import AgentConfig, T2NavAgent, run_episode
from t2nav.core.overrides import dump_yaml, from_dict, to_dict
from t2nav.evaluation.runs.lines import config_hash
from t2nav.perception.config import EncoderConfig
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.toy import two_room_world


def _play(final_guess: str, max_steps: int = 120):
    """One toy episode at an unreachable verify threshold: every check is rejected."""
    world, eps = two_room_world(WorldConfig(max_steps=max_steps))
    cfg = AgentConfig.ablation("full", encoder=EncoderConfig("histogram")).with_values(
        {"navigator.verify_score": float("inf"), "final_guess": final_guess, "matching.reid": "off"}
    )  # re-identification off: the toy world runs without torch (the Python 3.9 core suite)
    agent = T2NavAgent(cfg, world.config)
    out = run_episode(world, eps[0], agent, seed=0)
    return out, agent


def test_on_ends_in_a_final_guess_and_off_never_guesses():
    on, agent_on = _play("on")
    assert on.agent.stop_kind == "final_guess" and on.stopped
    assert agent_on.navigator.final_guess
    off, agent_off = _play("off")
    assert off.agent.stop_kind == "none" and not off.stopped
    assert not agent_off.navigator.final_guess
    assert len(off.actions) == 120  # it ran out the budget
    assert all(not v.final_guess for v in off.agent.verifications)
    assert off.agent.verifications  # it did check candidates, and rejected them all


def test_the_switch_parses_on_off_and_refuses_other_values():
    assert AgentConfig().final_guess == "on"
    assert AgentConfig().with_values({"final_guess": "off"}).final_guess == "off"
    for bad in ("false", "no", "maybe", True):
        with pytest.raises(ValueError, match="final_guess"):
            AgentConfig().with_values({"final_guess": bad})
    assert AgentConfig.ablation("full-noguess") == AgentConfig.ablation("full").with_values(
        {"final_guess": "off"}
    )
    with pytest.raises(ValueError, match="full-noguess"):
        AgentConfig.ablation("nope")


def test_the_switch_enters_the_hash_only_when_off():
    full, off = AgentConfig.ablation("full"), AgentConfig.ablation("full-noguess")
    assert "final_guess" not in full.canonical_view(rule=1)
    assert off.canonical_view(rule=1)["final_guess"] == "off"
    wc = WorldConfig()
    assert config_hash(full, wc) != config_hash(off, wc)
    assert 'final_guess: "off"' in dump_yaml(to_dict(off))
    assert from_dict(AgentConfig(), to_dict(off)) == off
