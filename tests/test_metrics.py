"""Metrics on hand-made trajectories with hand-computed values at 1.0 m and 0.1 m."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.evaluation.metrics import (
    SUCCESS_DISTANCES_M,
    EpisodeTracker,
    episode_metrics,
    metric_key,
    path_length,
    spl,
    success,
    summarize,
)

# Four forward steps and two turns in place: 0.25 * 4 = 1.0 m travelled.
L_PATH = [
    [0.0, 0.0, 0.0],
    [0.25, 0.0, 0.0],
    [0.5, 0.0, 0.0],
    [0.5, 0.0, 0.0],  # turn: no motion
    [0.5, 0.0, -0.25],
    [0.5, 0.0, -0.5],
]


def test_keys_and_thresholds():
    assert SUCCESS_DISTANCES_M == (1.0, 0.1)
    assert metric_key("spl", 0.1) == "spl@0.1m" and metric_key("success", 1) == "success@1.0m"


def test_path_length_hand_values():
    assert path_length(L_PATH) == pytest.approx(1.0)
    assert path_length([[0, 0], [3, 4]]) == pytest.approx(5.0)
    assert path_length([[1.0, 0.0, 2.0]]) == 0.0
    with pytest.raises(ValueError, match="positions"):
        path_length([1.0, 2.0, 3.0])


def test_success_at_1m_not_at_10cm():
    # stopped 0.5 m from the nearest view point, d0 = 0.8 m, p = 1.0 m
    m = episode_metrics(L_PATH, True, 0.5, 0.8)
    assert m["success@1.0m"] == 1.0 and m["spl@1.0m"] == pytest.approx(0.8)
    assert m["success@0.1m"] == 0.0 and m["spl@0.1m"] == 0.0
    assert m["path_length"] == pytest.approx(1.0) and m["steps"] == 5
    assert m["distance_to_goal"] == 0.5 and m["stop_called"] == 1.0


def test_success_at_both_thresholds():
    # 0.05 m from a view point: success at both; d0 = 0.9 m < p = 1.0 m -> SPL 0.9
    m = episode_metrics(L_PATH, True, 0.05, 0.9)
    assert m["success@1.0m"] == m["success@0.1m"] == 1.0
    assert m["spl@1.0m"] == pytest.approx(0.9) and m["spl@0.1m"] == pytest.approx(0.9)


def test_path_shorter_than_d0_caps_spl_at_one():
    # STOP inside the 1 m ring before covering d0: SPL = d0 / max(d0, p) = 1
    m = episode_metrics(L_PATH[:3], True, 0.7, 1.2)
    assert m["path_length"] == pytest.approx(0.5)
    assert m["spl@1.0m"] == pytest.approx(1.0)
    # the paper's printed formula max(p, l) / l would give 1.2 / 1.2 = 1 here but 1.25 for p=1.5
    assert spl(1.0, 1.2, 1.5) == pytest.approx(0.8)


def test_no_stop_means_no_success():
    m = episode_metrics(L_PATH, False, 0.01, 0.8)
    assert m["success@1.0m"] == 0.0 and m["spl@1.0m"] == 0.0 and m["stop_called"] == 0.0


def test_threshold_is_strict_and_unreachable_fails():
    assert success(True, 1.0, 1.0) == 0.0
    assert success(True, 0.999, 1.0) == 1.0
    assert success(True, 0.1, 0.1) == 0.0
    assert success(True, math.inf, 1.0) == 0.0
    with pytest.raises(ValueError, match="success_distance_m"):
        success(True, 0.5, 0.0)


def test_spl_edge_cases():
    assert spl(1.0, 0.0, 0.0) == 1.0  # started on a view point and stopped
    assert spl(0.0, 3.0, 1.0) == 0.0
    assert spl(1.0, 4.0, 10.0) == pytest.approx(0.4)
    with pytest.raises(ValueError, match="start_distance_m"):
        spl(1.0, -1.0, 2.0)
    with pytest.raises(ValueError, match="path_length_m"):
        spl(1.0, 1.0, math.nan)


def test_tracker_matches_function_and_summary():
    t = EpisodeTracker(start_distance_m=0.8)
    for p in L_PATH:
        t.add(p)
    m1 = t.finish(stop_called=True, distance_to_goal_m=0.5)
    assert m1 == episode_metrics(np.array(L_PATH), True, 0.5, 0.8)
    m2 = episode_metrics(L_PATH, True, 0.05, 0.9)
    m3 = episode_metrics(L_PATH, False, 3.0, 2.0)
    s = summarize([m1, m2, m3])
    assert s["episodes"] == 3
    assert s["success@1.0m"] == pytest.approx(2 / 3)
    assert s["success@0.1m"] == pytest.approx(1 / 3)
    assert s["spl@1.0m"] == pytest.approx((0.8 + 0.9 + 0.0) / 3)
    assert s["spl@0.1m"] == pytest.approx(0.9 / 3)
    sd = np.std([1.0, 1.0, 0.0], ddof=1)
    assert s["success@1.0m_sem"] == pytest.approx(sd / math.sqrt(3))
    with pytest.raises(ValueError, match="rows"):
        summarize([])
