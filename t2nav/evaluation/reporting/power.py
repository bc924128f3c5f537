"""What a split can resolve: the smallest paired Δ detectable at 80% power, by houses.

For each comparison of Table II against the baseline (same perception, same episodes), the
paired differences ``d_i = a_i - b_i`` (percent points) give the standard error of their mean
in two ways:

- **over houses** (the default, :func:`clustered_se`): the cluster-robust (CR1) variance
  ``H / (H - 1) * sum_h (D_h - mean * n_h)^2 / N^2``, with ``D_h`` the sum of a house's
  differences, ``n_h`` its episode count, ``N = sum n_h`` and ``H`` houses; with equal house
  sizes this is the variance of the house means over ``H``;
- **over episodes**: ``s / sqrt(N)``, as if episodes were independent.

The smallest detectable Δ (two-sided test at ``alpha``, power ``power``) is
``(t_{1 - alpha/2} + t_{power}) * SE`` with Student-t quantiles on ``H - 1`` degrees of
freedom (``N - 1`` over episodes): the usual normal-approximation formula with the few-cluster
correction. Houses needed for a target Δ scales the clustered SE by ``sqrt(H / H')`` (houses
like the ones measured, as many episodes each) and takes the smallest ``H'`` whose detectable Δ
is at most the target.

Introduced in notebook 07.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy import stats as sps

from t2nav.evaluation.reporting.cited import TABLE2_PAPER
from t2nav.evaluation.reporting.provenance_caption import provenance_of
from t2nav.evaluation.reporting.stats import cluster_totals, paired_values
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import by_perception

#: Two-sided significance level and power of the detectable-Δ figures (design: the
#: conventional 0.05 and 80%).
ALPHA = 0.05
POWER = 0.8

#: Table II's comparisons against the baseline and the metrics the power table covers.
COMPARISONS = ("term", "tslc", "full")
POWER_METRICS = (("success_1m", "SR@1.0m", "sr"), ("spl_1m", "SPL@1.0m", "spl"))


def clustered_se(d: Sequence[float], houses: Sequence[Any]) -> float:
    """Cluster-robust (CR1) standard error of the mean of ``d`` over ``houses``.

    Parameters
    ----------
    d : (n,) float, e.g. paired differences in percent points
    houses : (n,) labels, each value's house

    Returns
    -------
    float, in the units of ``d``

    Raises
    ------
    ValueError
        If fewer than two houses are given.

    Introduced in notebook 07.
    """
    x = np.asarray(d, dtype=np.float64).reshape(-1)
    sums, counts = cluster_totals(x, houses, "houses")
    h = sums.size
    if h < 2:
        raise ValueError(f"houses: need at least 2 houses for a clustered SE, got {h}")
    total = counts.sum()
    resid = sums - counts * (sums.sum() / total)
    return float(np.sqrt(h / (h - 1) * np.sum(resid**2)) / total)


def episode_se(d: Sequence[float]) -> float:
    """Standard error ``s / sqrt(n)`` of the mean of ``d`` (episodes independent).

    Introduced in notebook 07.
    """
    x = np.asarray(d, dtype=np.float64).reshape(-1)
    if x.size < 2:
        raise ValueError(f"d: need at least 2 values for a standard error, got {x.size}")
    return float(x.std(ddof=1) / np.sqrt(x.size))


def detectable_delta(se: float, dof: int, alpha: float = ALPHA, power: float = POWER) -> float:
    """Smallest true Δ a two-sided level-``alpha`` test detects with probability ``power``.

    ``(t_{1 - alpha/2, dof} + t_{power, dof}) * se``.

    Introduced in notebook 07.
    """
    if dof < 1:
        raise ValueError(f"dof must be >= 1, got {dof!r}")
    if not (0.0 < alpha < 1.0 and 0.0 < power < 1.0):
        raise ValueError(f"alpha and power must be in (0, 1), got {alpha!r}, {power!r}")
    return float((sps.t.ppf(1.0 - alpha / 2.0, dof) + sps.t.ppf(power, dof)) * se)


def houses_needed(
    se: float, n_houses: int, target: float, alpha: float = ALPHA, power: float = POWER
) -> int:
    """Fewest houses (like the measured ones) whose detectable Δ is at most ``target``.

    The clustered SE measured on ``n_houses`` houses scales as ``sqrt(n_houses / H')``.

    Introduced in notebook 07.
    """
    if not target > 0.0:
        raise ValueError(f"target must be > 0, got {target!r}")
    # t's quantiles exceed the normal's, so the normal approximation's count is a lower bound
    z = sps.norm.ppf(1.0 - alpha / 2.0) + sps.norm.ppf(power)
    h = max(2, int(np.floor(n_houses * (z * se / target) ** 2)))
    while detectable_delta(se * np.sqrt(n_houses / h), h - 1, alpha, power) > target:
        h += 1
    return h


def paper_gains() -> dict[tuple[str, str], float]:
    """``{(config, "sr" | "spl"): gain}``: the paper's Table II gains over its baseline.

    Introduced in notebook 07.
    """
    rows = {r.config: r for r in TABLE2_PAPER}
    base = rows["baseline"]
    return {
        (c, m): getattr(rows[c], m) - getattr(base, m) for c in COMPARISONS for m in ("sr", "spl")
    }


def power_rows(runs: dict) -> list[dict[str, Any]]:
    """One dict per perception x comparison x metric: Δ, SEs, detectable Δ, paper's gain.

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}

    Introduced in notebook 07.
    """
    gains = paper_gains()
    out = []
    for perception, p_runs in by_perception(runs).items():
        base = p_runs.get("baseline")
        for cfg in COMPARISONS:
            if base is None or cfg not in p_runs:
                continue
            for field, label, key in POWER_METRICS:
                d, houses = paired_values(p_runs[cfg], base, field)
                n_h = len(set(houses))
                if n_h < 2:
                    continue  # one house: no clustered SE (the table says so)
                se_h, se_e = clustered_se(d, houses), episode_se(d)
                out.append(
                    {
                        "perception": perception,
                        "comparison": f"{cfg} − baseline",
                        "metric": label,
                        "n": int(d.size),
                        "houses": n_h,
                        "delta": float(d.mean()),
                        "se_houses": se_h,
                        "se_episodes": se_e,
                        "mde_houses": detectable_delta(se_h, n_h - 1),
                        "mde_episodes": detectable_delta(se_e, d.size - 1),
                        "paper_gain": gains[(cfg, key)],
                        "houses_for_paper_gain": houses_needed(se_h, n_h, gains[(cfg, key)]),
                    }
                )
    return out


def power_table(runs: dict) -> Table:
    """The ``power`` table: what the split resolves for each Table II comparison.

    Introduced in notebook 07.
    """
    cols = ["Perception", "Comparison", "Metric", "N", "Houses", "Δ", "SE", "SE ep."]
    cols += ["MDE 80%", "MDE ep.", "Paper's gain", "Paper's gain ≥ MDE", "Houses for paper's"]
    rows = []
    for r in power_rows(runs):
        rows.append(
            [
                r["perception"],
                r["comparison"],
                r["metric"],
                str(r["n"]),
                str(r["houses"]),
                f"{r['delta']:+.1f}",
                f"{r['se_houses']:.2f}",
                f"{r['se_episodes']:.2f}",
                f"{r['mde_houses']:.1f}",
                f"{r['mde_episodes']:.1f}",
                f"{r['paper_gain']:+.2f}",
                "yes" if r["paper_gain"] >= r["mde_houses"] else "no",
                str(r["houses_for_paper_gain"]),
            ]
        )
    notes = [
        "Percent points. SE: standard error of the mean paired difference, cluster-robust over"
        " houses (scene_id); 'ep.' treats episodes as independent. MDE 80%: the smallest true"
        f" Δ a two-sided test at alpha {ALPHA} detects with {POWER:.0%} power,"
        " (t_{1-alpha/2} + t_{power}) x SE with H - 1 degrees of freedom (N - 1 for 'ep.')."
        " Paper's gain: its Table II row minus its baseline (200 HM3D episodes). Houses for"
        " paper's: houses like these (as many episodes each) needed for MDE <= the paper's"
        " gain. The SEs are those of the kit's own paired differences; a larger true effect"
        " may come with another variance.",
    ]
    if not rows:
        notes.append("No comparison spans two houses or more: nothing to estimate.")
    return Table(
        cols,
        rows,
        "What the split resolves: smallest detectable paired Δ at 80% power (kit runs only)",
        notes,
        align="lll" + "r" * 10,
        wide=True,
        provenance=provenance_of(runs, ("baseline", *COMPARISONS)),
    )
