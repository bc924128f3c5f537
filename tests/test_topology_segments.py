"""TSLC detections that mean loops: the segments mode and the two diagnostics of issue 27
(t2nav.topology.detector, t2nav.topology.trajectory, t2nav.topology.diagnostics)."""

from __future__ import annotations

import numpy as np
import pytest

from t2nav.core.record import LoopEvent
from t2nav.topology import TSLCConfig
from t2nav.topology.diagnostics import detection_diagnostics, history_detections, replay
from t2nav.topology.synthetic import block_trajectory

SIDE, STEP = 2.5, 0.25  # a 2.5 m square block: one lap is 40 steps of 0.25 m
LAP = int(4 * SIDE / STEP)


def lap_then_still() -> np.ndarray:
    """One lap, four steps south out of the start corner, then standing still to t = 70."""
    tail = [(0.0, -STEP * (i + 1), -np.pi / 2) for i in range(4)]
    still = [tail[-1]] * (71 - LAP - len(tail))
    return np.vstack([block_trajectory(1)[:LAP], tail, still])


def laps(n: int, noise_m: float = 0.02) -> np.ndarray:
    """``n`` laps round the block and back to the start, positions with seeded noise."""
    return block_trajectory(n, noise_m=noise_m, seed=0)


def test_block_trajectory_goes_round_and_back():
    one = block_trajectory(1)
    assert one.shape == (LAP + 1, 3) and np.allclose(one[0], one[-1])
    assert np.allclose(one[10], [SIDE, 0.0, np.pi / 2]) and np.allclose(
        one[30], [0, SIDE, 1.5 * np.pi]
    )
    assert np.allclose(np.hypot(*np.diff(one[:, :2], axis=0).T), STEP)


GUARDS = dict(min_features=1, exclude_recent_signatures=0)


def test_a_cumulative_diagram_unchanged_matches_itself_at_distance_zero():
    # r_search 0.5 m keeps only the signatures taken where the agent stands, (0, -1)
    det = replay(lap_then_still(), TSLCConfig(mode="cumulative", r_search_m=0.5, **GUARDS))
    steps = [s.step for s in det.signatures]
    assert [(s.first, s.last) for s in det.signatures][-2:] == [(0, 60), (0, 70)]  # cumulative
    i50, i60 = steps.index(50), steps.index(60)
    # no new distinct pose after t = 43: the diagrams of t = 50, 60, 70 are one and the same
    assert det.signatures[i50].diagram.shape[0] == 1  # the block's cycle
    assert np.array_equal(det.signatures[i50].diagram, det.signatures[i60].diagram)
    found = history_detections(det)
    # t = 60 matches t = 50, its previous signature; t = 70 ties 50 and 60 and takes the first
    assert [(t, s, d) for t, s, d, _ in found] == [(60, 50, 0.0), (70, 50, 0.0)]
    diag = detection_diagnostics(found)
    assert diag["share_previous"] == 0.5 and diag["share_zero"] == 1.0
    assert diag["median_matched_m"] == 0.0 and diag["median_steps_back"] == 15.0


@pytest.mark.parametrize("r_search_m", [0.5, 3.0])
def test_segments_mode_does_not_fire_on_an_unchanged_diagram(r_search_m):
    cfg = TSLCConfig(mode="segments", segment_poses=20, r_search_m=r_search_m, **GUARDS)
    det = replay(lap_then_still(), cfg)
    assert history_detections(det) == []
    assert det.signatures[-1].first == 51 and det.signatures[-1].last == 70


def test_segments_mode_fires_on_a_real_loop_round_a_block():
    cfg = TSLCConfig(mode="segments", segment_poses=LAP, **GUARDS)
    poses = laps(4)
    det = replay(poses, cfg)
    found = history_detections(det)
    assert found, "a second lap round the block must be recognised"
    by_step = {s.step: s for s in det.signatures}
    for t, s, d, metres in found:
        assert by_step[s].last < by_step[t].first  # the earlier stretch ends first
        assert t - s >= LAP and 0.0 < d < cfg.theta_w
        assert metres == pytest.approx(float(np.hypot(*(poses[t, :2] - poses[s, :2]))))
    # the lap that ends back at the start (t = 80) matches the first one (t = 40)
    assert (80, 40) in [(t, s) for t, s, _, _ in found]
    diag = detection_diagnostics(found)
    assert diag["share_previous"] == 0.0 and diag["share_zero"] == 0.0


def test_diagnostics_read_loop_events_and_bad_input():
    events = [LoopEvent(30, 20, (0.0, 0.0), 1.0, 0.0), LoopEvent(90, 40, (0.0, 0.0), 0.6, 0.9)]
    diag = detection_diagnostics(events)
    assert diag["detections"] == 2 and diag["share_previous"] == 0.5
    assert diag["share_zero"] == 0.5 and diag["median_matched_m"] is None
    assert detection_diagnostics([])["share_previous"] is None
    with pytest.raises(ValueError, match="poses"):
        replay(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="segment_poses"):
        TSLCConfig(segment_poses=0)
