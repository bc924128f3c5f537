"""TeRM readings on hand-built cases: a twin seen first from afar, the gate, two high tracks
(t2nav.memory.readings, t2nav.memory.gates; issue 27)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.core import registry
from t2nav.evaluation.study import protocol
from t2nav.memory import TeRMConfig
from t2nav.memory.beliefs import CandidateBeliefs
from t2nav.memory.config import CALIBRATE

GAMMA, HALF = 0.95, 0.5  # the paper's gamma; exp(-lam * Delta) with Delta = 0.5, lam = 2 ln 2
OBJECT = np.array([4.0, 0.0, 0.5])
FAR = np.array([1.0, 0.0], dtype=np.float32)
# a re-encoded close view at chord distance 0.5 from the far encoding: 2 sin(a / 2) = 0.5
ANGLE = 2.0 * math.asin(0.25)
CLOSE = np.array([math.cos(ANGLE), math.sin(ANGLE)], dtype=np.float32)
VERIFY = (0.475, 0.525)  # oracle / learned


def approach(reading: str, far: float, close: float, **fields) -> CandidateBeliefs:
    """Ten far views (cached feature, camera 0.25 m closer each step), then the close view."""
    b = CandidateBeliefs(True, TeRMConfig(reading=reading, **fields))
    for t in range(10):
        b.update(t, [(1, OBJECT, FAR, "chair", far)], camera_xy=np.array([0.25 * t, 0.0]))
    b.update(10, [(1, OBJECT, CLOSE, "chair", close)], camera_xy=np.array([3.0, 0.0]))
    return b


def test_the_four_readings_are_registered_and_frame_mean_is_the_default():
    assert registry.names("term_reading") == (
        "frame_mean",
        "multiview_gate",
        "twin_aware",
        "view_evidence",
    )
    assert TeRMConfig().reading == "frame_mean"
    with pytest.raises(ValueError, match="TeRMConfig.reading"):
        TeRMConfig(reading="nope")
    with pytest.raises(ValueError, match="gate_views"):
        TeRMConfig(gate_views=0)
    assert CALIBRATE == ("tau", "lam", "alpha", "sigma_p_m")
    # the study runs every registered reading, and each group keeps every default
    groups = {g.split(".", 1)[1]: s for g, s in protocol.STAGE1.items() if s["module"] == "term"}
    assert set(groups) == set(registry.names("term_reading"))
    for spec in groups.values():
        for name in {k for _, over in spec["candidates"] for k in over if k != "term.reading"}:
            values = {over.get(name) for _, over in spec["candidates"]}
            assert getattr(TeRMConfig(), name.split(".", 1)[1]) in values


def test_frame_mean_passes_the_twin_and_rejects_the_goal():
    # ten identical views: mass 1 + 0.95 + ... + 0.95^9 = (1 - 0.95^10) / 0.05 = 8.0253
    mass10 = (1.0 - GAMMA**10) / (1.0 - GAMMA)
    carried = GAMMA * HALF * mass10  # the close view's edge: gamma * exp(-lam * 0.5)
    twin, goal = approach("frame_mean", 0.70, 0.30), approach("frame_mean", 0.30, 0.80)
    assert carried == pytest.approx(3.8120, abs=1e-4)
    assert twin.belief(1) == pytest.approx((0.70 * carried + 0.30) / (carried + 1), abs=1e-6)
    assert twin.belief(1) == pytest.approx(0.6169, abs=1e-4)  # in the 0.59-0.65
    assert goal.belief(1) == pytest.approx(0.4039, abs=1e-4)  # in the 0.36-0.44
    assert 1.0 / (carried + 1.0) == pytest.approx(0.2078, abs=1e-4)  # the close view's weight
    for thr in VERIFY:
        assert twin.belief(1) >= thr and goal.belief(1) < thr
        assert twin.stop_ok(1, 0.30, thr)  # frame_mean never gates


def test_view_evidence_rejects_the_twin_and_passes_the_goal():
    # counted: t = 0 (first), t = 5 (camera moved 1.25 m > 1.0 m), t = 10 (a new encoding)
    twin, goal = approach("view_evidence", 0.70, 0.30), approach("view_evidence", 0.30, 0.80)
    assert twin.reading.views(1) == [(0, 0.70), (5, 0.70), (10, 0.30)]
    w = np.array([GAMMA**10 * HALF, GAMMA**5 * HALF, 1.0])  # 0.29937, 0.38689, 1
    assert twin.reading.edge_weights(1, 10) == pytest.approx(w, abs=1e-6)
    assert twin.mass(1) == pytest.approx(1.68626, abs=1e-5)
    assert twin.belief(1) == pytest.approx(0.46279, abs=1e-5)
    assert goal.belief(1) == pytest.approx(0.59651, abs=1e-5)
    assert 1.0 / twin.mass(1) == pytest.approx(0.5930, abs=1e-4)  # the close view's weight
    for thr in VERIFY:
        assert twin.belief(1) < thr <= goal.belief(1)


def test_view_evidence_counts_a_turned_bearing_and_ignores_a_repeat():
    cfg = TeRMConfig(reading="view_evidence")
    b = CandidateBeliefs(True, cfg)
    b.update(0, [(1, OBJECT, FAR, "chair", 0.5)], camera_xy=np.array([0.0, 0.0]))
    b.update(1, [(1, OBJECT, FAR, "chair", 0.6)], camera_xy=np.array([0.0, 0.0]))  # a repeat
    assert b.reading.views(1) == [(0, 0.6)] and b.belief(1) == pytest.approx(0.6)
    # 0.9 m away but seen from 4 m at 0.9 / 4 rad = 12.9 deg: not new; from 2 m: 45 deg, new
    b.update(2, [(1, OBJECT, FAR, "chair", 0.2)], camera_xy=np.array([0.0, 0.9]))
    assert len(b.reading.views(1)) == 1
    b.update(3, [(1, OBJECT, FAR, "chair", 0.2)], camera_xy=np.array([2.0, 2.0]))
    assert b.reading.views(1) == [(0, 0.2), (3, 0.2)]


def test_view_evidence_drops_a_view_that_placed_the_object_elsewhere():
    # sim = 0.5 + 0.5 exp(-d / 0.5) > 0.6 needs d < 0.5 ln 5 = 0.80 m
    b = CandidateBeliefs(True, TeRMConfig(reading="view_evidence"))
    b.update(0, [(1, OBJECT + [1.0, 0, 0], FAR, "chair", 0.9)], camera_xy=np.array([0.0, 0.0]))
    b.update(1, [(1, OBJECT, CLOSE, "chair", 0.3)], camera_xy=np.array([0.0, 0.0]))
    assert b.reading.edge_weights(1, 1) == pytest.approx([0.0, 1.0])
    assert b.belief(1) == pytest.approx(0.3)


@pytest.mark.parametrize("k, ok", [(1, True), (2, True), (3, True), (4, False)])
def test_multiview_gate_needs_the_close_score_and_k_agreeing_views(k, ok):
    goal = approach("multiview_gate", 0.30, 0.80, gate_views=k)
    assert goal.reading.agreeing_views(1) == 3  # 0.30, 0.30, 0.80 all >= 0.2, all linked
    assert goal.stop_ok(1, 0.80, 0.475) is ok
    assert goal.stop_ok(1, 0.40, 0.475) is False  # the fresh close score must pass
    strict = approach("multiview_gate", 0.30, 0.80, gate_views=k, gate_agree_score=0.35)
    assert strict.reading.agreeing_views(1) == 1
    assert strict.stop_ok(1, 0.80, 0.475) is (k == 1)


def test_twin_aware_judges_two_high_tracks_against_each_other():
    b = CandidateBeliefs(True, TeRMConfig(reading="twin_aware"))
    twin, goal = np.array([0.0, 3.0, 0.5]), np.array([0.0, -3.0, 0.5])
    cam = np.array([0.0, 0.0])
    b.update(0, [(7, twin, FAR, "chair", 0.70), (8, goal, CLOSE, "chair", 0.75)], camera_xy=cam)
    assert b.memory.retrieve_tracks("chair") == {0: (0.0, 7), 1: (0.0, 8)}
    assert b.reading.rival_scores(8) == {7: pytest.approx(0.70)}
    assert b.stop_ok(8, 0.75, 0.475) is False  # 0.75 < 0.70 + 0.1
    assert b.stop_ok(8, 0.85, 0.475) is True
    assert b.stop_ok(7, 0.30, 0.475) is False  # the twin, judged close: rival 8 scored 0.85
    assert b.reading.rival_scores(8) == {7: pytest.approx(0.30)}  # its close score now counts
    assert b.stop_ok(8, 0.75, 0.475) is True  # no high rival left


def test_twin_aware_lists_only_the_window():
    b = CandidateBeliefs(True, TeRMConfig(reading="twin_aware", K=2))
    cam = np.array([0.0, 0.0])
    b.update(0, [(7, np.array([0.0, 3.0, 0.5]), FAR, "chair", 0.9)], camera_xy=cam)
    for t in (1, 2):
        b.update(t, [(8, np.array([0.0, -3.0, 0.5]), CLOSE, "chair", 0.6)], camera_xy=cam)
    assert b.reading.rival_scores(8) == {}  # node 7 left the window of K = 2 snapshots
    assert b.stop_ok(8, 0.6, 0.475) is True


def test_frame_mean_reading_is_todays_rule_bit_for_bit():
    """The frame_mean reading against the rule written out (the old CandidateBeliefs loop)."""
    rng = np.random.default_rng(3)
    b = CandidateBeliefs(True)
    belief, mass = 0.0, 0.0
    for t in range(12):
        s = float(rng.uniform())
        out = b.update(t, [(1, OBJECT, FAR, "chair", s)])
        m = (GAMMA * mass) if t else 0.0  # identical features: w = gamma * exp(0)
        belief, mass = (m * belief + s) / (m + 1.0), m + 1.0
        assert out[1] == belief and b.mass(1) == mass


def test_a_reading_enters_the_hashes_only_where_it_differs():
    from t2nav.agent.config import AgentConfig
    from t2nav.agent.hashing import resolved_view

    base = AgentConfig.ablation("term")
    other = AgentConfig.ablation("term").with_values({"term.reading": "view_evidence"})
    assert "reading" not in base.canonical_view(rule=1)["term"]
    assert other.canonical_view(rule=1)["term.reading"] == "view_evidence"
    assert "term.reading" not in resolved_view(base)
    assert resolved_view(other)["term.reading"] == "view_evidence"


@pytest.mark.parametrize("reading", ["frame_mean", "view_evidence", "multiview_gate"])
def test_stop_bound_is_the_threshold_where_stop_ok_flips(reading):
    """A run at verify = inf replays any threshold exactly: stop_ok(tau) == (bound >= tau)."""
    goal = approach(reading, 0.30, 0.80, gate_views=3)
    for close in (0.2, 0.5, 0.8):
        bound = goal.stop_bound(1, close)
        expected = math.inf if reading in ("frame_mean", "view_evidence") else close
        assert bound == expected
        for tau in (0.1, 0.3, 0.45, 0.5, 0.55, 0.9):
            assert goal.stop_ok(1, close, tau) is (bound >= tau)
    lonely = approach("multiview_gate", 0.30, 0.80, gate_views=4)  # 3 views agree, 4 needed
    assert lonely.stop_bound(1, 0.8) == -math.inf


def test_twin_aware_bound_does_not_depend_on_the_threshold():
    b = CandidateBeliefs(True, TeRMConfig(reading="twin_aware"))
    cam = np.array([0.0, 0.0])
    twin, goal = np.array([0.0, 3.0, 0.5]), np.array([0.0, -3.0, 0.5])
    b.update(0, [(7, twin, FAR, "chair", 0.70), (8, goal, CLOSE, "chair", 0.75)], camera_xy=cam)
    assert b.stop_bound(8, 0.75) == -math.inf  # 0.75 < 0.70 + 0.1
    assert b.stop_bound(8, 0.85) == math.inf
    assert CandidateBeliefs(False, TeRMConfig()).stop_bound(8, 0.1) == math.inf  # TeRM off
