"""Smallest detectable paired Δ: clustered SE by hand, t quantiles from scipy, the power table."""

from __future__ import annotations

import numpy as np
import pytest
from fakes import house_lines
from scipy import stats as sps

from t2nav.evaluation.reporting.power import (
    clustered_se,
    detectable_delta,
    episode_se,
    houses_needed,
    paper_gains,
    power_rows,
    power_table,
)


def test_clustered_se_equal_houses_is_the_se_of_house_means():
    rng = np.random.default_rng(2)
    d = rng.normal(size=(6, 4)) + rng.normal(size=(6, 1)) * 3.0  # 6 houses, 4 episodes each
    houses = np.repeat(np.arange(6), 4)
    means = d.mean(axis=1)
    assert clustered_se(d.ravel(), houses) == pytest.approx(means.std(ddof=1) / np.sqrt(6))
    assert episode_se(d.ravel()) == pytest.approx(d.std(ddof=1) / np.sqrt(24))
    with pytest.raises(ValueError, match="at least 2 houses"):
        clustered_se([1.0, 2.0], ["a", "a"])


def test_clustered_se_unequal_houses_by_hand():
    # houses a: [2, 4] (sum 6), b: [0] (sum 0); mean 6 / 3 = 2; residuals 6 - 2 * 2 = 2 and
    # 0 - 2 * 1 = -2; CR1 variance 2 / 1 * (4 + 4) / 3^2 = 16 / 9
    assert clustered_se([2.0, 4.0, 0.0], ["a", "a", "b"]) == pytest.approx(4.0 / 3.0)


def test_detectable_delta_and_houses_needed():
    z = sps.norm.ppf(0.975) + sps.norm.ppf(0.8)  # 2.80 for alpha 0.05, power 0.8
    assert detectable_delta(1.0, 100_000) == pytest.approx(z, rel=1e-4)
    assert detectable_delta(2.0, 23) == pytest.approx(
        2.0 * (sps.t.ppf(0.975, 23) + sps.t.ppf(0.8, 23))
    )
    mde = detectable_delta(2.0, 23)
    assert houses_needed(2.0, 24, mde) == 24  # the measured design already reaches it
    # half the Δ: SE / 2 needs 4x the houses; t's quantiles shrink with them, so a little less
    assert 3.5 * 24 < houses_needed(2.0, 24, mde / 2.0) < 4 * 24
    assert houses_needed(2.0, 24, mde * 1.01) <= 24
    with pytest.raises(ValueError, match="target"):
        houses_needed(2.0, 24, 0.0)


def test_paper_gains_are_table_two_differences():
    g = paper_gains()
    assert g[("term", "sr")] == pytest.approx(8.83) and g[("tslc", "sr")] == pytest.approx(6.06)
    assert g[("full", "sr")] == pytest.approx(9.46) and g[("tslc", "spl")] == pytest.approx(0.65)


def test_power_table_on_crafted_runs():
    houses = np.repeat([f"h{i}" for i in range(4)], 5).tolist()
    base = house_lines("baseline", [0] * 20, houses)
    tslc = house_lines("tslc", [1] * 5 + [0] * 10 + [1] * 5, houses)  # +100 in 2 of 4 houses
    rows = power_rows({"baseline": base, "tslc": tslc})
    sr = next(r for r in rows if r["metric"] == "SR@1.0m")
    assert (sr["n"], sr["houses"], sr["delta"]) == (20, 4, pytest.approx(50.0))
    assert sr["se_houses"] == pytest.approx(np.std([100, 0, 0, 100], ddof=1) / 2)
    assert sr["mde_houses"] == pytest.approx(detectable_delta(sr["se_houses"], 3))
    t = power_table({"baseline": base, "tslc": tslc})
    row = next(r for r in t.rows if r[2] == "SR@1.0m")
    assert row[:6] == ["learned", "tslc − baseline", "SR@1.0m", "20", "4", "+50.0"]
    assert row[10:12] == ["+6.06", "no"]  # an SE of 29 points cannot resolve the paper's +6.1
    one_house = {"baseline": base[:5], "tslc": tslc[:5]}
    assert power_rows(one_house) == [] and "two houses" in power_table(one_house).notes[-1]
