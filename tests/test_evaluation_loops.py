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


# --- issue 18: revisits by mode, strict matches -------------------------------------------


def test_revisits_take_the_agents_mode_and_split_where_it_changes():
    from t2nav.evaluation.metrics.loops import loop_truth

    pos = _walk((3, 0), (0, 3), (-3, 0), (0, -3))  # one event at the closing, steps a..48
    ((a, b),) = loop_events(revisit_steps(pos))
    explore = ["exploring"] * len(pos)
    t = loop_truth(pos, [], modes=explore)
    assert t.events_by_mode == {"exploring": 1, "approaching": 0, "verifying": 0, "final_guess": 0}
    assert t.events_exploring == 1
    back = ["exploring"] * a + ["final_guess"] * (len(pos) - a)  # going back to a candidate
    t = loop_truth(pos, [], modes=back)
    assert (t.events_exploring, t.events_by_mode["final_guess"]) == (0, 1)
    split = ["exploring"] * (a + 2) + ["approaching"] * (len(pos) - a - 2)
    t = loop_truth(pos, [], modes=split)
    assert len(t.events) == 1 and sum(t.events_by_mode.values()) == 2
    with pytest.raises(ValueError, match="modes"):
        loop_truth(pos, [], modes=explore[:-1])


def test_a_detection_is_strictly_true_only_at_the_place_it_matched():
    from t2nav.evaluation.metrics.loops import loop_truth

    pos = _walk((3, 0), (0, 3), (-3, 0), (0, -3))  # the closing steps are near step 0
    modes = ["exploring"] * len(pos)
    right = loop_truth(pos, [47], matched_steps=[0], modes=modes)
    wrong = loop_truth(pos, [47], matched_steps=[24], modes=modes)  # (3, 3): 4.2 m away
    assert right.detections_true == wrong.detections_true == 1  # lenient: both true
    assert (right.detections_true_strict, right.events_detected_exploring) == (1, 1)
    assert (wrong.detections_true_strict, wrong.events_detected_exploring) == (0, 0)
    assert revisit_steps(pos).tolist() == [44, 45, 46, 47, 48]
    purposeful = ["exploring"] * 40 + ["verifying"] * (len(pos) - 40)  # returns to a candidate
    t = loop_truth(pos, [47], matched_steps=[0], modes=purposeful)
    assert (t.events_exploring, t.detections_true_strict, t.detections_true) == (0, 0, 1)
    late = ["exploring"] * 45 + ["verifying"] * (len(pos) - 45)  # step 44 still exploring
    t = loop_truth(pos, [47], matched_steps=[0], modes=late)
    assert (t.events_exploring, t.detections_true_strict, t.events_detected_exploring) == (1, 1, 1)
    assert loop_truth(pos, [47]).detections_true_strict is None  # no modes: not computed


def test_strict_labels_and_counts_by_hand():
    xz = np.array([[0.0, 0.0], [5.0, 0.0], [0.2, 0.0], [5.1, 0.0]])
    rv = np.array([False, False, True, True])
    steps, matched = np.array([2, 3, 3]), np.array([0, 0, 1])
    lab = revisits.strict_labels(rv, xz, steps, matched, window=1)
    assert lab.tolist() == [True, False, True]  # step 3 is at 5.1 m: near step 1, not 0
    assert revisits.strict_labels(rv, xz, [3], [-1], window=1).tolist() == [False]
    c = revisits.strict_pr_counts([True, True, False], lab, [True, True, True])
    assert c == {"tp": 1, "fp": 1, "fn": 2, "n": 3}
    with pytest.raises(ValueError, match="positions"):
        revisits.strict_labels(rv, xz[:3], steps, matched)


def test_record_loop_truth_reads_modes_and_matched_steps_from_the_record():
    from t2nav.core.record import AgentLog, EpisodeRecord, LoopEvent, RunTimings, StepRecord
    from t2nav.evaluation.metrics.loops import position_modes, record_loop_truth

    pos = _walk((3, 0), (0, 3), (-3, 0), (0, -3))
    n = len(pos) - 1
    steps = [
        StepRecord(t, (0.0, 0.0, 0.0), 1, "none", 0.0, None, None, {}, 0, {}, mode="exploring")
        for t in range(n)
    ]
    log = AgentLog({}, 0, {}, steps=steps, loop_detections=[LoopEvent(47, 0, (0.0, 0.0), 1, 0)])
    rec = EpisodeRecord("e", [1] * n, pos, log, RunTimings(0, 0, 0, n, None))
    assert position_modes(rec) == ["exploring"] * (n + 1)
    t = record_loop_truth(rec)
    assert (t.detections_true_strict, t.events_exploring, t.events_detected_exploring) == (1, 1, 1)


def test_replayed_loop_truth_scores_another_detector_on_the_same_path():
    from t2nav.core.record import AgentLog, EpisodeRecord, RunTimings, StepRecord
    from t2nav.evaluation.metrics.loops import replayed_loop_truth
    from t2nav.topology.synthetic import block_trajectory

    poses = block_trajectory(4, noise_m=0.02, seed=0)  # four laps round a 2.5 m block
    n = len(poses)
    steps = [
        StepRecord(t, tuple(p), 1, "none", 0.0, None, None, {}, 0, {}, mode="exploring")
        for t, p in enumerate(poses)
    ]
    world = np.column_stack([poses[:, 0], np.zeros(n), poses[:, 1]])  # (x, height, z)
    world = np.vstack([world, world[-1:]])
    rec = EpisodeRecord(
        "e", [1] * n, world, AgentLog({}, 0, {}, steps=steps), RunTimings(0, 0, 0, n, None)
    )
    cfg = TSLCConfig(mode="segments", segment_poses=40, min_features=1, exclude_recent_signatures=0)
    truth, events = replayed_loop_truth(rec, cfg)
    assert [(e.t, e.matched_step) for e in events][:2] == [(80, 40), (90, 40)]
    assert truth.detections == len(events) == 9
    # on repeated laps every step from 36 on revisits, and each window (t - 10, t] passes within
    # 1 m of the matched place (t = 90 matched step 40, the start corner, passed at 81-84 again)
    assert truth.revisit_steps[0] == 36
    assert truth.detections_true_strict == 9
    assert (truth.events_exploring, truth.events_detected_exploring) == (1, 1)


def _sweep_run(pos, matched_k, exploring=True):
    """A replayed calibration run: signatures at steps 0, 10, 20, 30 and 48; the last one
    matches signature ``matched_k`` (distance 0, every other 5)."""
    from t2nav.topology.sweep import SignatureRow

    n = len(pos)
    rows = [
        SignatureRow(s, 3, np.arange(k), np.full(k, 3), np.full(k, 5.0))
        for k, s in enumerate(range(0, 31, 10))
    ]
    d = np.full(4, 5.0)
    d[matched_k] = 0.0
    rows.append(SignatureRow(48, 3, np.arange(4), np.full(4, 3), d))
    return {
        "checks": [],
        "steps": n - 1,
        "table": rows,
        "revisits": revisits.true_revisits(pos[:, [0, 2]]),
        "key": "k",
        "xz": pos[:, [0, 2]],
        "exploring": np.full(n, exploring),
    }


def _setting(rows, theta=0.1):
    return next(
        r
        for r in rows
        if (r["theta_w"], r["min_features"]) == (theta, 1) and r["exclude_recent_signatures"] == 0
    )


def test_calibration_sweeps_score_tslc_strictly_or_leniently():
    from t2nav.evaluation.calibration.sweeps import tslc_rows

    pos = _walk((3, 0), (0, 3), (-3, 0), (0, -3))  # revisits 44..48, near step 0
    assert _setting(tslc_rows([_sweep_run(pos, 0)], 0.5, 10, "strict"))["tp"] == 1
    far = _setting(tslc_rows([_sweep_run(pos, 2)], 0.5, 10, "strict"))  # step 20 at (3, 2)
    assert (far["tp"], far["fp"], far["fn"]) == (0, 1, 1)
    assert _setting(tslc_rows([_sweep_run(pos, 2)], 0.5, 10, "lenient"))["tp"] == 1
    idle = _setting(tslc_rows([_sweep_run(pos, 0, exploring=False)], 0.5, 10, "strict"))
    assert (idle["tp"], idle["fp"], idle["fn"]) == (0, 1, 0)  # no exploring revisit at all
    with pytest.raises(ValueError, match="strict loop truth"):
        tslc_rows([{**_sweep_run(pos, 0), "xz": None}], 0.5, 10, "strict")
    with pytest.raises(ValueError, match="truth"):
        tslc_rows([_sweep_run(pos, 0)], 0.5, 10, "loose")


def test_detection_fields_count_matches_of_the_previous_signature_and_zero_distances():
    from types import SimpleNamespace

    from t2nav.core.record import LoopEvent
    from t2nav.evaluation.metrics.loops import detection_fields

    ev = [
        LoopEvent(30, 20, np.zeros(2), 1.0, 0.0),  # previous signature, distance 0
        LoopEvent(40, 30, np.zeros(2), 0.9, 0.2),  # previous signature only
        LoopEvent(90, 20, np.zeros(2), 1.0, 0.0),  # distance 0 only
        LoopEvent(95, 40, np.zeros(2), 0.5, 1.3),  # neither
    ]
    record = SimpleNamespace(agent=SimpleNamespace(loop_detections=ev))
    assert detection_fields(record, 10) == {
        "loop_detections_previous": 2,
        "loop_detections_zero": 2,
    }
    assert detection_fields(record, 5) == {"loop_detections_previous": 0, "loop_detections_zero": 2}
