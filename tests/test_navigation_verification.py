"""Honest verification before STOP, stop kinds, and the agent without any world id."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fakes import NoIdWorld

from t2nav.agent import AgentConfig, T2NavAgent, run_episode
from t2nav.core.contracts import Action
from t2nav.graphs.config import MatchingConfig
from t2nav.graphs.scene_graph import ObjectNode
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.verification import Verifier, framing_turn, replay_threshold
from t2nav.perception.config import DetectorConfig, EncoderConfig
from t2nav.perception.types import Detection
from t2nav.worlds.toy import two_room_world

#: Toy agents run without torch: the histogram encoder and no Lite0 re-identification.
TORCH_FREE = MatchingConfig(reid="off")


def toy(name="full", **overrides):
    world, eps = two_room_world()
    cfg = AgentConfig.ablation(
        name, encoder=EncoderConfig("histogram"), matching=TORCH_FREE, **overrides
    )
    return T2NavAgent(cfg, world.config), world, eps


def test_framing_turn_toward_the_cut_side():
    assert framing_turn((10, 0, 50, 40), 160) == Action.TURN_LEFT
    assert framing_turn((10, 120, 50, 160), 160) == Action.TURN_RIGHT
    assert framing_turn((10, 20, 50, 140), 160) is None  # fully in view
    assert framing_turn((0, 20, 120, 140), 160) is None  # cut top / bottom: turning won't help
    assert framing_turn((10, 0, 50, 160), 160) is None  # wider than the frame


def test_verifier_bounds_turns_and_never_oscillates():
    node = ObjectNode(0, "chair", np.zeros(3), visible_bbox=(10, 0, 50, 40))
    v = Verifier(0.6, max_turns=2)
    assert v.next_turn(node, 160) == Action.TURN_LEFT
    v.turned(Action.TURN_LEFT)
    node.visible_bbox = (10, 130, 50, 160)  # overshot: now cut on the right
    assert v.next_turn(node, 160) is None  # turning back would oscillate: judge this view
    v.new_target()
    node.visible_bbox = (10, 0, 50, 40)
    v.turned(Action.TURN_LEFT)
    v.turned(Action.TURN_LEFT)
    assert v.next_turn(node, 160) is None  # budget spent


def test_judge_kinds():
    v = Verifier(0.6, 3)
    assert v.judge(5, 2, 0.7, False)[1] == "verified"
    check, kind = v.judge(5, 2, 0.5, False)
    assert kind is None and not check.accepted
    check, kind = v.judge(5, 2, 0.5, True)
    assert kind == "final_guess" and check.accepted and check.final_guess
    assert v.judge(5, 2, 0.7, True)[1] == "verified"  # passed the threshold on the final guess


def test_stop_follows_a_reencoded_close_view():
    ag, world, eps = toy("full")
    out = run_episode(world, eps[0], ag, seed=0)
    log = out.agent
    assert out.stopped and log.stop_kind == "verified"
    last = log.verifications[-1]
    assert last.accepted and last.t == len(out.actions) - 1
    assert last.score >= ag.config.verify_threshold()
    node = ag.sg.nodes[last.node]
    assert node.encoded_step == last.t  # the judged view is this step's, freshly encoded
    assert log.perception == "oracle" and log.config["perception"] == "oracle"


def test_an_unreachable_verify_score_leaves_only_final_guesses():
    ag, world, eps = toy("baseline", navigator=NavigatorConfig(verify_score=1.01))
    out = run_episode(world, eps[0], ag, seed=0)
    log = out.agent
    assert all(not v.accepted or v.final_guess for v in log.verifications)
    assert log.stop_kind == ("final_guess" if out.stopped else "none")
    assert any(not v.accepted for v in log.verifications)  # candidates were checked and rejected


class ColourKeyDetector:
    """A test detector that reads RGB only: pixels whose chromaticity matches a known colour."""

    reads_ids = False

    def __init__(self, colours: dict[str, tuple[int, int, int]]) -> None:
        self.colours = colours
        self.calls = 0

    def detect(self, rgb, depth, instance_ids):
        assert instance_ids is None, "the agent passed world ids to a learned detector"
        self.calls += 1
        x = np.asarray(rgb, dtype=float)
        chroma = x / np.maximum(x.sum(-1, keepdims=True), 1.0)
        out = []
        for label, c in self.colours.items():
            ref = np.asarray(c, float) / sum(c)
            mask = np.abs(chroma - ref).max(-1) < 0.02
            if mask.sum() >= 4:
                out.append(Detection(mask=mask, label=label.split("#")[0], score=0.9))
        return out


@pytest.mark.parametrize("name", ["baseline", "full"])
def test_episode_without_any_world_id(name):
    world, eps = two_room_world()
    colours = {f"{o.category}#{o.oid}": o.color for o in world.objects}
    det = ColourKeyDetector(colours)
    cfg = AgentConfig.ablation(
        name,
        encoder=EncoderConfig("histogram"),
        matching=TORCH_FREE,
        detector=DetectorConfig("learned"),
        perception_interval_steps=1,
    )
    ag = T2NavAgent(cfg, world.config, detector=det)
    out = run_episode(NoIdWorld(world), eps[0], ag, seed=0)
    assert det.calls == len(out.actions) + 1  # every frame (interval 1) and the goal image
    assert out.agent.perception == "learned"
    assert out.agent.goal_graph["central"] is not None
    assert out.stopped and world.geodesic_distance_to_goal() < 1.0


def test_verify_threshold_is_calibrated_per_perception():
    from t2nav.agent.config import VERIFY_SCORES

    assert AgentConfig().verify_threshold() == VERIFY_SCORES["oracle"]
    learned = AgentConfig(detector=DetectorConfig("learned"))
    assert learned.verify_threshold() == VERIFY_SCORES["learned"]
    lower = learned.with_values({"navigator.verify_score": 0.4})
    assert lower.verify_threshold() == 0.4
    assert set(VERIFY_SCORES) == {"oracle", "learned"}


def test_config_checks_perception():
    with pytest.raises(ValueError, match="DetectorConfig.name"):
        AgentConfig(detector=DetectorConfig("groundingdino"))
    with pytest.raises(TypeError):
        NavigatorConfig(stop_score=0.5)  # replaced by verify_score


def _fields(cfg: AgentConfig) -> dict:
    return {f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg)}


def test_threshold_replay_is_exact():
    world, eps = two_room_world()
    hist = AgentConfig(encoder=EncoderConfig("histogram"), matching=TORCH_FREE)
    inf = hist.with_values({"navigator.verify_score": float("inf")})
    ref = T2NavAgent(AgentConfig.ablation("full", **_fields(inf)), world.config)
    out = run_episode(world, eps[0], ref, seed=0)
    checks = [
        (t, s, fg, world.geodesic_distance_to_goal(out.positions[t]))
        for t, _, s, fg in ref.navigator.verifier.history
    ]
    assert any(not fg for _, _, fg, _ in checks)
    scores = sorted({round(s, 3) for _, s, fg, _ in checks if not fg})
    for tau in [scores[0] - 0.01, scores[-1], 0.55]:
        t, kind, ok = replay_threshold(checks, tau)
        cfg = hist.with_values({"navigator.verify_score": tau})
        ag = T2NavAgent(AgentConfig.ablation("full", **_fields(cfg)), world.config)
        o = run_episode(world, eps[0], ag, seed=0)
        n = len(o.actions) - int(o.stopped)
        assert o.actions[:n] == out.actions[:n]  # the same steps up to the stop
        assert (len(o.actions) - 1 if o.stopped else None) == t
        assert o.agent.stop_kind == kind
        assert ok == (o.stopped and world.geodesic_distance_to_goal(o.positions[-1]) < 1.0)


def test_judge_with_a_bound_and_its_replay_agree():
    """The history keeps min(score, bound): replaying a threshold gives the live decision."""
    import math

    from t2nav.navigation.verification import Verifier, replay_threshold

    cases = [(0.7, 0.6), (0.7, -math.inf), (0.5, math.inf), (0.4, 0.9)]
    for tau in (0.3, 0.45, 0.55, 0.65, 0.75):
        for score, bound in cases:
            v = Verifier(tau, 3)
            _, kind = v.judge(5, 1, score, False, bound=bound)
            live = kind == "verified"
            _, replay_kind, _ = replay_threshold(
                [(t, s, fg, 0.5) for t, _, s, fg in v.history], tau
            )
            assert live is (replay_kind == "verified") is (score >= tau and bound >= tau)
