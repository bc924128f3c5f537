"""The house-clustered bootstrap: hand-computed distributions, widening, pairing, determinism."""

from __future__ import annotations

import numpy as np
import pytest
from fakes import house_lines

from t2nav.evaluation.reporting.stats import (
    bootstrap_ci,
    bootstrap_means,
    cluster_bootstrap_ci,
    cluster_bootstrap_means,
    clustered_difference,
    paired_difference,
)


def test_two_houses_by_hand():
    # house a: two 1s, house b: three 0s. Resampling 2 houses: {a, a} -> 1 (p 1/4),
    # {b, b} -> 0 (p 1/4), {a, b} -> 2 / 5 = 0.4 (p 1/2): totals over totals, not house means
    means = cluster_bootstrap_means([1, 1, 0, 0, 0], list("aabbb"), n_resamples=20_000, seed=1)
    assert set(np.round(np.unique(means), 12)) == {0.0, 0.4, 1.0}
    share = {v: float(np.mean(np.isclose(means, v))) for v in (0.0, 0.4, 1.0)}
    assert share[0.4] == pytest.approx(0.5, abs=0.02) and share[1.0] == pytest.approx(
        0.25, abs=0.02
    )


def test_one_episode_per_house_is_the_episode_bootstrap():
    x = np.random.default_rng(4).normal(size=30)
    clustered = cluster_bootstrap_means(x, [f"h{i}" for i in range(30)], n_resamples=500, seed=7)
    np.testing.assert_array_equal(clustered, bootstrap_means(x, n_resamples=500, seed=7))


def test_clustering_widens_the_interval_when_houses_differ():
    # 10 houses of 10 episodes; the difference is +100 in every episode of 5 houses and 0 in
    # the other 5: episodes look like 100 independent draws (SE 5), houses are only 10 (SE ~16)
    d = np.repeat([100.0, 0.0] * 5, 10)
    houses = np.repeat([f"h{i}" for i in range(10)], 10)
    e_lo, e_hi = bootstrap_ci(d, n_resamples=4000, seed=0)
    c_lo, c_hi = cluster_bootstrap_ci(d, houses, n_resamples=4000, seed=0)
    assert (c_hi - c_lo) > 2.5 * (e_hi - e_lo)
    assert c_lo < 50.0 < c_hi and c_hi - c_lo == pytest.approx(2 * 1.96 * 50 / np.sqrt(10), rel=0.2)


def test_deterministic_and_seeded():
    d = np.random.default_rng(0).integers(0, 2, size=40).astype(float)
    houses = np.repeat(list("abcdefgh"), 5)
    assert cluster_bootstrap_ci(d, houses, seed=3) == cluster_bootstrap_ci(d, houses, seed=3)
    m3, m4 = (cluster_bootstrap_means(d, houses, n_resamples=100, seed=k) for k in (3, 4))
    assert not np.array_equal(m3, m4)
    with pytest.raises(ValueError, match="5 values but 4 cluster labels"):
        cluster_bootstrap_means([1, 2, 3, 4, 5], list("aabb"))
    with pytest.raises(ValueError, match="confidence"):
        cluster_bootstrap_ci([1.0, 2.0], ["a", "b"], confidence=1.5)


def test_clustered_difference_keeps_pairs_and_counts_houses():
    houses = ["a"] * 3 + ["b"] * 3 + ["c"] * 2
    a = house_lines("full", [1, 1, 1, 0, 1, 0, 1, 1], houses)
    b = list(reversed(house_lines("baseline", [0, 0, 0, 0, 1, 0, 1, 0], houses)))  # order differs
    d = clustered_difference(a, b, "success_1m", n_resamples=2000, seed=0)
    assert (d.n, d.n_houses) == (8, 3)
    assert d.houses.mean == d.episodes.mean == pytest.approx(100.0 * 4 / 8)
    ep = paired_difference(a, b, "success_1m", n_resamples=2000, seed=0)
    assert (d.episodes.low, d.episodes.high) == pytest.approx((ep.low, ep.high))
    # by hand: per-house sums of differences (percent) 300, 0, 100 over 3, 3, 2 episodes
    want = cluster_bootstrap_ci([100.0] * 3 + [0.0] * 4 + [100.0], houses, 0.95, 2000, 0)
    assert (d.houses.low, d.houses.high) == pytest.approx(want)
    assert d.houses.signed().startswith("+50.0 [") and d.episodes.interval().startswith("[+")
