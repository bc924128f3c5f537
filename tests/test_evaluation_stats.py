"""Bootstrap intervals against hand-computed bootstrap distributions and scipy."""

from __future__ import annotations

import numpy as np
import pytest

from t2nav.evaluation.reporting.stats import (
    bootstrap_ci,
    bootstrap_means,
    paired_bootstrap_ci,
    paired_difference,
    summarize,
)


def test_two_point_sample_by_hand():
    # resample means of [0, 1]: 0 (p 1/4), 0.5 (p 1/2), 1 (p 1/4)
    means = bootstrap_means([0.0, 1.0], n_resamples=20_000, seed=3)
    assert set(np.unique(means)) == {0.0, 0.5, 1.0}
    assert np.mean(means == 0.5) == pytest.approx(0.5, abs=0.02)
    assert bootstrap_ci([0.0, 1.0], confidence=0.95) == (0.0, 1.0)
    assert bootstrap_ci([0.0, 1.0], confidence=0.4) == (0.5, 0.5)  # 30th and 70th pct


def test_three_point_sample_by_hand():
    # [0, 0, 1]: mean k/3 with k ~ Binomial(3, 1/3): P = 8/27, 12/27, 6/27, 1/27
    # cumulative 0.296, 0.741, 0.963, 1.0 -> 5th pct 0, 95th pct 2/3, 97.5th pct 1
    assert bootstrap_ci([0, 0, 1], confidence=0.90) == pytest.approx((0.0, 2 / 3))
    assert bootstrap_ci([0, 0, 1], confidence=0.95) == pytest.approx((0.0, 1.0))


def test_constant_sample_and_seeding():
    assert bootstrap_ci([0.7] * 5) == pytest.approx((0.7, 0.7))
    x = np.random.default_rng(0).random(50)
    assert bootstrap_ci(x, seed=1) == bootstrap_ci(x, seed=1)
    assert bootstrap_ci(x, seed=1) != bootstrap_ci(x, seed=2)


def test_agrees_with_scipy_percentile_bootstrap():
    stats = pytest.importorskip("scipy.stats")
    x = (np.random.default_rng(1).random(200) < 0.6).astype(float)
    ours = bootstrap_ci(x, n_resamples=20_000, seed=0)
    ref = stats.bootstrap(
        (x,),
        np.mean,
        n_resamples=20_000,
        method="percentile",
        confidence_level=0.95,
        random_state=0,
    ).confidence_interval
    assert ours[0] == pytest.approx(ref.low, abs=0.01)
    assert ours[1] == pytest.approx(ref.high, abs=0.01)


def test_paired_interval_is_tighter_than_unpaired():
    rng = np.random.default_rng(0)
    difficulty = rng.random(100)
    a = (difficulty < 0.7).astype(float)
    b = (difficulty < 0.6).astype(float)  # b fails on a superset of a's failures
    m, lo, hi = paired_bootstrap_ci(a, b)
    assert m == pytest.approx(a.mean() - b.mean())
    assert lo >= 0.0  # every paired difference is >= 0
    la, ha = bootstrap_ci(a)
    assert hi - lo < ha - la
    with pytest.raises(ValueError, match="pair up"):
        paired_bootstrap_ci(a, b[:-1])


def _lines(successes, spls, scene="s"):
    return [
        {
            "episode_id": str(i),
            "scene_id": scene,
            "success_1m": bool(s),
            "spl_1m": p,
            "success_0p2m": False,
            "spl_0p2m": 0.0,
            "success_0p1m": False,
            "spl_0p1m": 0.0,
        }
        for i, (s, p) in enumerate(zip(successes, spls))
    ]


def test_summarize_in_percent():
    s = summarize(_lines([1, 1, 0, 1], [0.5, 1.0, 0.0, 0.5]))
    assert s.n == 4
    assert s["success_1m"].mean == pytest.approx(75.0)
    assert s["spl_1m"].mean == pytest.approx(50.0)
    assert s["success_0p1m"].fmt() == "0.0 [0.0, 0.0]"
    lo, hi = bootstrap_ci([100.0, 100.0, 0.0, 100.0])
    assert (s["success_1m"].low, s["success_1m"].high) == (lo, hi)
    with pytest.raises(ValueError, match="empty"):
        summarize([])


def test_paired_difference_matches_by_key():
    a = _lines([1, 1, 0], [1.0, 0.5, 0.0])
    b = list(reversed(_lines([0, 1, 0], [0.0, 0.5, 0.0])))
    d = paired_difference(a, b, "success_1m")
    assert d.mean == pytest.approx(100.0 / 3)
