"""The agent's parts: timer, decision scores and stage, embodiment passed on, driving."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest

from t2nav.agent import AgentConfig, T2NavAgent
from t2nav.agent.log import STEP_PARTS, TIMING_PARTS, rounded
from t2nav.core.contracts import Action
from t2nav.core.timing import PartTimer
from t2nav.graphs.matching import best_candidate, stage_for
from t2nav.mapping.config import MapConfig
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.memory.beliefs import CandidateBeliefs
from t2nav.navigation.driving import FieldFollower, approach_ring
from t2nav.navigation.planner import Planner
from t2nav.perception.config import EncoderConfig
from t2nav.worlds.config import WorldConfig


def test_part_timer_sums_parts_and_laps():
    timer = PartTimer(("a", "b"))
    assert timer.totals == {"a": 0.0, "b": 0.0}
    with timer.part("a"):
        time.sleep(0.002)
        with timer.part("b"):  # nested: counts toward both
            time.sleep(0.002)
    first = timer.lap_ms(("a", "b", "c"))
    assert first["a"] >= first["b"] >= 2.0 - 1e-9 and first["c"] == 0.0
    timer.new_lap()
    with timer.part("b"):
        pass
    assert timer.lap_ms(("a",)) == {"a": 0.0}
    assert timer.totals["b"] >= timer.lap["b"]
    assert set(timer.totals_s(("a", "b"))) == {"a", "b"}
    with pytest.raises(KeyError), timer.part("c"):  # the part is timed even on an error
        raise KeyError("x")
    assert timer.totals["c"] >= 0.0


def test_best_candidate_and_stage():
    assert best_candidate({}) is None
    assert best_candidate({4: 0.7, 2: 0.7, 9: 0.1}) == 2  # ties: the smaller id
    assert stage_for(0.0, {1: 0.9}, 0.55) == "none"
    assert stage_for(0.5, {1: 0.9}, 0.55) == "full"
    assert stage_for(0.5, {1: 0.2}, 0.55) == "partial"
    assert stage_for(0.5, {}, 0.55) == "partial"


def test_decision_scores_use_beliefs_only_with_term():
    scores = {3: 0.2, 5: 0.6}
    base = CandidateBeliefs(False)
    base.update(0, [(3, np.zeros(3), np.ones(2), "chair", 0.9)])
    assert base.decision_scores(scores) == scores
    term = CandidateBeliefs(True)
    f = np.array([1.0, 0.0])
    for t in range(3):
        term.update(t, [(3, np.array([1.0, 0.0, 0.5]), f, "chair", 0.9)])
    got = term.decision_scores(scores)
    assert got[3] == pytest.approx(0.9) and got[5] == 0.6  # 5 never observed: its score


def test_agent_passes_the_configured_embodiment_on():
    wc = replace(WorldConfig(), agent_radius_m=0.15, turn_angle_deg=45.0, agent_height_m=1.0)
    agent = T2NavAgent(AgentConfig(encoder=EncoderConfig("histogram")), wc)
    assert agent.planner.hard_cells == 3  # 0.15 m / 0.05 m cells (default radius: 2)
    assert Planner().hard_cells == 2
    assert agent.planner.turns_per_revolution == 8
    occ = OccupancyMap.for_world(wc, MapConfig(cell_m=0.05, size_m=10.0))
    assert occ.obstacle_max_m == pytest.approx(1.3) and occ.camera_height_m == wc.camera_height_m
    assert OccupancyMap().obstacle_max_m == pytest.approx(1.18)


def test_approach_ring_and_field_follower():
    ring = approach_ring(np.array([1.0, 2.0]), radii=(0.5, 1.0), n=8)
    assert ring.shape == (16, 2)
    np.testing.assert_allclose(np.hypot(*(ring - [1.0, 2.0]).T), [0.5] * 8 + [1.0] * 8)
    occ = OccupancyMap(cell_m=0.05, size_m=8.0)
    occ.explored[:] = True
    occ.free_seen[:] = True
    drive = FieldFollower(Planner(), replan_interval_steps=4, inflate_m=0.15)
    pose = np.array([0.0, 0.0, 0.0])
    action, reachable = drive.go(occ, np.array([[2.0, 0.0]]), ("frontier", (2.0, 0.0)), pose, 0)
    assert action == Action.MOVE_FORWARD and reachable
    field = drive.field
    drive.record(action, pose[:2])
    drive.go(occ, np.array([[2.0, 0.0]]), ("frontier", (2.0, 0.0)), pose, 1)
    assert drive.field is field  # same sub-goal, fresh field: reused
    drive.go(occ, np.array([[-2.0, 0.0]]), ("frontier", (-2.0, 0.0)), pose, 2)
    assert drive.field is not field  # a new sub-goal re-solves
    for _ in range(8):  # forward without moving: stuck, an escape turn
        drive.record(Action.MOVE_FORWARD, pose[:2])
    action, _ = drive.go(occ, np.array([[2.0, 0.0]]), ("frontier", (2.0, 0.0)), pose, 3)
    assert action in (Action.TURN_LEFT, Action.TURN_RIGHT) and drive.field is None


def test_log_parts_and_rounding():
    assert STEP_PARTS[-1] == "decision" and len(STEP_PARTS) == 7
    assert {"frontiers", "planning"} <= set(TIMING_PARTS)
    assert rounded(np.array([math.pi, -1.23456]), 2) == (3.14, -1.23)
