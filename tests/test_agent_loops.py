"""TeRM beliefs and TSLC in the loop: one bad view does not flip a belief; a detected loop
blacklists its region and changes the chosen frontier."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from fakes import room_with_two_openings

from t2nav.agent import AgentConfig, T2NavAgent
from t2nav.agent.config import AGENT_TSLC
from t2nav.agent.episode import observe, open_truth_channel
from t2nav.graphs.config import MatchingConfig
from t2nav.graphs.matching import MatchResult
from t2nav.memory.beliefs import CandidateBeliefs
from t2nav.perception.config import EncoderConfig
from t2nav.worlds.toy import two_room_world

#: Toy agents run without torch: the histogram encoder and no Lite0 re-identification.
TORCH_FREE = MatchingConfig(reid="off")


def test_term_belief_resists_one_misleading_view():
    term, base = CandidateBeliefs(True), CandidateBeliefs(False)
    f = np.array([1.0, 0.0, 0.0])
    p = np.array([2.0, 0.0, 0.5])
    for t in range(10):
        obs = [(7, p + 0.02 * t, f, "chair", 0.8)]
        term.update(t, obs)
        base.update(t, obs)
    bad = [(7, p, f, "chair", 0.1)]
    b_term = term.update(10, bad)[7]
    b_base = base.update(10, bad)[7]
    assert b_base == pytest.approx(0.1)
    assert b_term > 0.6  # the accumulated mass outweighs one view
    assert term.mass(7) > 2.0
    # a new object does not inherit another's belief
    assert term.update(11, [(8, p + 5.0, f, "chair", 0.2)])[8] == pytest.approx(0.2)


def test_term_velocity_gate():
    b = CandidateBeliefs(True)
    f = np.array([0.0, 1.0])
    for t in range(8):  # a node moving 0.2 m per step along x
        b.update(t, [(3, np.array([0.2 * t, 0.0, 0.5]), f, "ball", 0.5)])
    pred = b.predicted_xy(3, np.array([1.4, 0.0, 0.5]), k=5)
    np.testing.assert_allclose(pred, [2.4, 0.0], atol=1e-6)
    still = CandidateBeliefs(True)
    for t in range(8):  # a static node with 1 cm of depth noise: no extrapolation
        still.update(t, [(3, np.array([1.0 + 0.01 * (t % 2), 0.0, 0.5]), f, "ball", 0.5)])
    np.testing.assert_allclose(still.predicted_xy(3, np.array([1.0, 0.0, 0.5]), 5), [1.0, 0.0])


def looping_trajectory(centre=(1.2, 0.0), radius=0.5, per_loop=16, n=56):
    out = []
    for k in range(n):
        a = 2 * math.pi * k / per_loop
        out.append(
            (
                centre[0] + radius * math.cos(a),
                centre[1] + radius * math.sin(a),
                math.atan2(math.sin(a + math.pi / 2), math.cos(a + math.pi / 2)),
            )
        )
    return np.array(out)


def agent_on_hand_map(name):
    world, eps = two_room_world()
    agent = T2NavAgent(
        AgentConfig.ablation(
            name, encoder=EncoderConfig("histogram"), matching=TORCH_FREE, tslc=HAND_MAP_TSLC
        ),
        world.config,
    )
    agent.reset(observe(world.reset(eps[0]), open_truth_channel(agent)), seed=0)
    return agent


#: The guards this hand-made loop was built for (one stored point needed, the last 6
#: signatures excluded: benchmark v2's train choice). Today's agent needs 3 points in both
#: diagrams, which this short trajectory's diagrams do not have; the test is about the
#: response, so it pins the guards it was drawn for.
HAND_MAP_TSLC = dataclasses.replace(AGENT_TSLC, min_features=1, exclude_recent_signatures=6)


@pytest.mark.parametrize("seed", [0])
def test_loop_detection_changes_the_chosen_frontier(seed):
    chosen = {}
    for name in ("baseline", "tslc"):
        agent = agent_on_hand_map(name)
        # 96 poses: with the agent's guards (both diagrams non-empty, the last 6 signatures
        # excluded) the first detection is at step 90 against step 20's one-loop diagram (with
        # 56 poses the old guards "detected" at step 50 against step 10's empty diagram)
        traj = looping_trajectory(n=96)
        events = [agent.update_loops(p, t) for t, p in enumerate(traj)]
        events = [e for e in events if e is not None]
        pose = traj[-1]
        m = MatchResult("none", 0.0, 0.0, 0.0)
        nav = agent.navigator
        occ = room_with_two_openings()
        nav.explorer.select(occ, pose[:2], len(traj), m.evidence_xy, m.evidence_w, nav.blacklist)
        chosen[name] = nav.explorer.xy.copy()
        if name == "tslc":
            assert events, "TSLC should detect the repeated loop"
            assert agent.episode_log().loop_detections == events
            assert nav.blacklist.contains((2.0, 0.0), len(traj))
        else:
            assert events == [] and len(nav.blacklist) == 0
    assert chosen["baseline"][0] > 0  # the near (east) opening
    assert chosen["tslc"][0] < 0  # the loop's region is blacklisted: the west opening
