"""Metrics on hand-made trajectories with hand-computed values at 1.0 m and 0.1 m."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.core.record import AgentLog, EpisodeRecord, RunTimings
from t2nav.evaluation.metrics.episode import (
    SUCCESS_DISTANCES_M,
    episode_metrics,
    metric_key,
    path_length,
    record_metrics,
    spl,
    success,
    summarize,
)
from t2nav.evaluation.runs.lines import FIELDS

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
    assert SUCCESS_DISTANCES_M == (1.0, 0.2, 0.1)
    assert metric_key("success", 0.2) == "success_0p2m"
    assert metric_key("spl", 0.1) == "spl_0p1m" and metric_key("success", 1) == "success_1m"
    assert metric_key("spl", 0.25) == "spl_0p25m"


def test_success_at_0p2m_is_strict_and_between_the_others():
    m = episode_metrics(L_PATH, True, 0.15, 0.8)
    assert m["success_1m"] and m["success_0p2m"] and not m["success_0p1m"]
    assert m["spl_0p2m"] == m["spl_1m"] and m["spl_0p1m"] == 0.0
    m = episode_metrics(L_PATH, True, 0.2, 0.8)  # strict: exactly 0.2 m fails
    assert m["success_1m"] and not m["success_0p2m"]


def test_metric_names_are_result_line_fields():
    m = episode_metrics(L_PATH, True, 0.5, 0.8)
    assert set(m) <= set(FIELDS)
    assert {metric_key(n, d) for n in ("success", "spl") for d in SUCCESS_DISTANCES_M} <= set(m)
    assert type(m["success_1m"]) is bool and type(m["stop_called"]) is bool
    assert type(m["steps"]) is int


def test_path_length_hand_values():
    assert path_length(L_PATH) == pytest.approx(1.0)
    assert path_length([[0, 0], [3, 4]]) == pytest.approx(5.0)
    assert path_length([[1.0, 0.0, 2.0]]) == 0.0
    with pytest.raises(ValueError, match="positions"):
        path_length([1.0, 2.0, 3.0])


def test_success_at_1m_not_at_10cm():
    # stopped 0.5 m from the nearest view point, d0 = 0.8 m, p = 1.0 m
    m = episode_metrics(L_PATH, True, 0.5, 0.8)
    assert m["success_1m"] == 1.0 and m["spl_1m"] == pytest.approx(0.8)
    assert m["success_0p1m"] == 0.0 and m["spl_0p1m"] == 0.0
    assert m["path_length_m"] == pytest.approx(1.0) and m["steps"] == 5
    assert m["distance_to_goal_m"] == 0.5 and m["stop_called"] == 1.0


def test_success_at_both_thresholds():
    # 0.05 m from a view point: success at both; d0 = 0.9 m < p = 1.0 m -> SPL 0.9
    m = episode_metrics(L_PATH, True, 0.05, 0.9)
    assert m["success_1m"] == m["success_0p1m"] == 1.0
    assert m["spl_1m"] == pytest.approx(0.9) and m["spl_0p1m"] == pytest.approx(0.9)


def test_path_shorter_than_d0_caps_spl_at_one():
    # STOP inside the 1 m ring before covering d0: SPL = d0 / max(d0, p) = 1
    m = episode_metrics(L_PATH[:3], True, 0.7, 1.2)
    assert m["path_length_m"] == pytest.approx(0.5)
    assert m["spl_1m"] == pytest.approx(1.0)
    # the paper's printed formula max(p, l) / l would give 1.2 / 1.2 = 1 here but 1.25 for p=1.5
    assert spl(1.0, 1.2, 1.5) == pytest.approx(0.8)


def test_no_stop_means_no_success():
    m = episode_metrics(L_PATH, False, 0.01, 0.8)
    assert m["success_1m"] == 0.0 and m["spl_1m"] == 0.0 and m["stop_called"] == 0.0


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


class _LineWorld:
    """Geodesic distance = Euclidean distance in x-z to a goal at (0.5, 0, -1.0)."""

    def geodesic_distance_to_goal(self, position=None) -> float:
        return float(np.hypot(position[0] - 0.5, position[2] + 1.0))


def _record(actions):
    agent = AgentLog(config={}, seed=0, goal_graph={})
    return EpisodeRecord("e", actions, L_PATH, agent, RunTimings(0.0, 0.0, 0.0, 5, None))


def test_record_metrics_measures_with_the_world():
    m1 = record_metrics(_LineWorld(), _record([1, 1, 2, 1, 0]))  # STOP last
    d0, d = math.hypot(0.5, 1.0), 0.5
    assert m1 == episode_metrics(np.array(L_PATH), True, d, d0)
    assert m1["d0_m"] == pytest.approx(d0) and m1["distance_to_goal_m"] == pytest.approx(d)
    assert m1["success_1m"] and m1["spl_1m"] == pytest.approx(d0 / max(d0, 1.0))
    late = record_metrics(_LineWorld(), _record([1, 1, 2, 1, 1]))  # the budget ran out
    assert not late["stop_called"] and not late["success_1m"] and late["spl_1m"] == 0.0


def test_summary_of_episodes():
    m1 = episode_metrics(L_PATH, True, 0.5, 0.8)
    assert m1 == episode_metrics(np.array(L_PATH), True, 0.5, 0.8)
    m2 = episode_metrics(L_PATH, True, 0.05, 0.9)
    m3 = episode_metrics(L_PATH, False, 3.0, 2.0)
    s = summarize([m1, m2, m3])
    assert s["episodes"] == 3
    assert s["success_1m"] == pytest.approx(2 / 3)
    assert s["success_0p1m"] == pytest.approx(1 / 3)
    assert s["spl_1m"] == pytest.approx((0.8 + 0.9 + 0.0) / 3)
    assert s["spl_0p1m"] == pytest.approx(0.9 / 3)
    sd = np.std([1.0, 1.0, 0.0], ddof=1)
    assert s["success_1m_sem"] == pytest.approx(sd / math.sqrt(3))
    with pytest.raises(ValueError, match="rows"):
        summarize([])
