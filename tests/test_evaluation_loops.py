"""Ground-truth revisits from world positions, and how loop detections match them.

The definition is t2nav.topology.revisits's, the one calibration scores TSLC with.
"""

from __future__ import annotations

import numpy as np
import pytest

from t2nav.evaluation.metrics.loops import loop_events, loop_truth, revisit_steps
from t2nav.topology import revisits
from t2nav.topology.config import TSLCConfig


def _walk(*legs, step=0.25):
    """World positions (y up) walking straight legs from (0, 0): [(dx, dz), ...] metres."""
    pts = [np.zeros(3)]
    for dx, dz in legs:
        n = int(round(np.hypot(dx, dz) / step))
        for _ in range(n):
            pts.append(pts[-1] + np.array([dx / n, 0.0, dz / n]))
    return np.array(pts)


def test_a_square_loop_is_one_event_at_its_closing():
    pos = _walk((3, 0), (0, 3), (-3, 0), (0, -3))  # 48 steps, back to the start
    rev = revisit_steps(pos)
    assert rev.size and rev.min() >= 30 and rev.max() == 48
    assert np.all(np.linalg.norm(pos[rev][:, [0, 2]], axis=1) <= 1.0)  # near the start
    assert loop_events(rev) == [(int(rev.min()), 48)]
    truth = loop_truth(pos, [47, 20])  # one detection at the closing, one mid-way
    assert (truth.detections, truth.detections_true, truth.events_detected) == (2, 1, 1)
    assert loop_truth(pos, [20]).events_detected == 0


def test_turning_on_the_spot_or_hovering_is_no_loop():
    still = np.zeros((200, 3))
    assert revisit_steps(still).size == 0  # never more than 2 m away
    hover = _walk(*[(1.5, 0), (-1.5, 0)] * 10)  # back and forth within 1.5 m
    assert revisit_steps(hover).size == 0
    truth = loop_truth(still, [80, 90, 100])  # notebook 05's empty-diagram matches
    assert truth.detections == 3 and truth.detections_true == 0 and truth.events == []


def test_out_and_back_needs_the_gap_and_the_distance():
    quick = _walk((2.5, 0), (-2.5, 0))  # 20 steps: back too soon
    assert revisit_steps(quick).size == 0
    slow = _walk((5, 0), (-5, 0))  # 40 steps, 5 m away
    rev = revisit_steps(slow)
    assert rev.tolist() == list(range(33, 41))  # step 33 at x = 1.75 m is 1.0 m from step 3
    # the radius is horizontal: the height column is ignored, and (T, 2) input works
    assert np.array_equal(revisit_steps(slow[:, [0, 2]]), rev)
    with pytest.raises(ValueError, match="positions"):
        revisit_steps(np.zeros((5, 4)))


def test_two_separate_returns_are_two_events():
    pos = _walk((5, 0), (-5, 0), (0, 5), (0, -5))
    events = loop_events(revisit_steps(pos))
    assert len(events) >= 2
    t = loop_truth(pos, [events[0][0], events[-1][1] + 5])
    assert t.events_detected == 2 and t.detections_true == 2


def test_a_detection_matches_only_the_revisits_of_its_window():
    pos = _walk((5, 0), (-5, 0))  # revisit steps 33..40
    assert loop_truth(pos, [42]).detections_true == 1  # (32, 42] holds revisits
    assert loop_truth(pos, [32]).detections_true == 0  # (22, 32] holds none
    assert loop_truth(pos, [21, 32]).events_detected == 0
    t = loop_truth(pos, [39])  # (29, 39]: the event's first steps
    assert (t.detections_true, t.events_detected) == (1, 1)


def test_evaluation_and_calibration_score_detections_alike():
    """Same revisits and same true detections as t2nav calibrate's scoring, on random walks."""
    from t2nav.agent.config import AgentConfig
    from t2nav.evaluation.calibration.sweeps import SUCCESS_M

    interval = AgentConfig().tslc.interval_steps
    assert (SUCCESS_M, interval) == (revisits.REVISIT_RADIUS_M, TSLCConfig.interval_steps)
    rng = np.random.default_rng(0)
    n_true = 0
    for _ in range(20):
        yaw = np.cumsum(rng.normal(0, 0.6, 300))
        xz = np.cumsum(0.25 * np.c_[np.cos(yaw), np.sin(yaw)], axis=0)
        pos = np.c_[xz[:, 0], np.zeros(len(xz)), xz[:, 1]]
        steps = np.arange(interval, len(pos), interval)  # TSLC decides every 10 steps
        fired = steps[rng.random(len(steps)) < 0.4]
        # calibrate.py: true_revisits(pos[:, [0, 2]]) (its defaults) and
        # pr_counts(detected, decision_labels(rv, steps, interval))
        rv = revisits.true_revisits(pos[:, [0, 2]])
        counts = revisits.pr_counts(np.isin(steps, fired), revisits.decision_labels(rv, steps))
        truth = loop_truth(pos, fired)
        assert np.array_equal(truth.revisit_steps, np.flatnonzero(rv))
        assert truth.detections_true == counts["tp"]
        assert truth.detections - truth.detections_true == counts["fp"]
        n_true += counts["tp"]
    assert n_true > 0  # the walks do revisit
