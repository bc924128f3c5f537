"""Summary statistics of result lines: means with seeded percentile-bootstrap intervals.

Choices:

- **Percentile bootstrap over episodes**, 10 000 resamples by default, seeded
  (``numpy.random.default_rng(seed)``), 95% level: the interval is the 2.5th and 97.5th
  percentiles (numpy's default linear interpolation) of the resampled means. Episodes are the
  unit of resampling because they are the independent draws of the benchmark.
- **Paired differences.** Two configurations run on the same episodes are compared by
  resampling episode indices jointly (:func:`paired_bootstrap_ci`), which is much tighter than
  two independent intervals because episode difficulty cancels.
- **Houses as the unit** (:func:`cluster_bootstrap_ci`, :func:`clustered_difference`). A
  split's episodes come in houses (``scene_id``; val: 24 houses of 10), and houses differ far
  more than episodes of one house do, so episodes are not independent draws. The clustered
  bootstrap resamples whole houses with replacement, keeping each house's episodes and their
  pairing, and takes the resample's mean over all its episodes (total over total, so a house
  counts by its number of episodes). It is the default of the kit's paired Δ in Table II and
  ``module_effects``; the episode-level interval is printed beside it.
- Rates and SPL are reported in percent, as in the paper's tables.

Introduced in notebook 06.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from t2nav.evaluation.metrics.episode import SUCCESS_DISTANCES_M, metric_key
from t2nav.evaluation.runs.lines import line_key

#: Metrics summarised in the tables: (result-line field, label), e.g. ("spl_0p1m", "SPL@0.1m").
METRICS = tuple(
    (metric_key(name, d), f"{label}@{d:.1f}m")
    for d in SUCCESS_DISTANCES_M
    for name, label in (("success", "SR"), ("spl", "SPL"))
)


def _as_array(values: Sequence[float], name: str) -> np.ndarray:
    x = np.asarray(values, dtype=np.float64).reshape(-1)
    if x.size == 0:
        raise ValueError(f"{name} is empty: cannot bootstrap zero episodes")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} contains non-finite values")
    return x


def bootstrap_means(
    values: Sequence[float], n_resamples: int = 10_000, seed: int = 0
) -> np.ndarray:
    """Means of ``n_resamples`` resamples (with replacement) of ``values``.

    Parameters
    ----------
    values : (n,) float
    n_resamples : int
    seed : int

    Returns
    -------
    (n_resamples,) float

    Introduced in notebook 07.
    """
    x = _as_array(values, "values")
    if n_resamples < 1:
        raise ValueError(f"n_resamples must be >= 1, got {n_resamples!r}")
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, x.size, size=(n_resamples, x.size))
    return x[idx].mean(axis=1)


def bootstrap_ci(
    values: Sequence[float],
    confidence: float = 0.95,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> tuple[float, float]:
    """Percentile-bootstrap confidence interval of the mean of ``values``.

    Parameters
    ----------
    values : (n,) float, e.g. per-episode success in {0, 1} or SPL in [0, 1]
    confidence : float in (0, 1)
    n_resamples : int
    seed : int

    Returns
    -------
    (low, high) : floats in the units of ``values``

    Introduced in notebook 06.
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    means = bootstrap_means(values, n_resamples=n_resamples, seed=seed)
    alpha = (1.0 - confidence) / 2.0
    lo, hi = np.percentile(means, [100.0 * alpha, 100.0 * (1.0 - alpha)])
    return float(lo), float(hi)


def cluster_totals(
    values: np.ndarray, clusters: Sequence[Any], name: str
) -> tuple[np.ndarray, np.ndarray]:
    """Per-cluster sums and counts of ``values``, clusters in order of first appearance.

    Returns
    -------
    sums, counts : (k,) float arrays for the k distinct labels of ``clusters``

    Introduced in notebook 07.
    """
    labels = list(clusters)
    if len(labels) != values.size:
        raise ValueError(f"{name}: {values.size} values but {len(labels)} cluster labels")
    index: dict[Any, int] = {}
    ids = np.array([index.setdefault(c, len(index)) for c in labels], dtype=np.int64)
    sums = np.bincount(ids, weights=values, minlength=len(index))
    counts = np.bincount(ids, minlength=len(index)).astype(np.float64)
    return sums, counts


def cluster_bootstrap_means(
    values: Sequence[float],
    clusters: Sequence[Any],
    n_resamples: int = 10_000,
    seed: int = 0,
) -> np.ndarray:
    """Means of ``n_resamples`` resamples of whole clusters (with replacement).

    Each resample draws as many clusters as there are, keeps every value of each drawn cluster
    and returns the sum of the drawn values over their number.

    Parameters
    ----------
    values : (n,) float
    clusters : (n,) hashable labels, e.g. each episode's ``scene_id``
    n_resamples : int
    seed : int

    Returns
    -------
    (n_resamples,) float

    Introduced in notebook 07.
    """
    x = _as_array(values, "values")
    if n_resamples < 1:
        raise ValueError(f"n_resamples must be >= 1, got {n_resamples!r}")
    sums, counts = cluster_totals(x, clusters, "clusters")
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, sums.size, size=(n_resamples, sums.size))
    return sums[idx].sum(axis=1) / counts[idx].sum(axis=1)


def cluster_bootstrap_ci(
    values: Sequence[float],
    clusters: Sequence[Any],
    confidence: float = 0.95,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> tuple[float, float]:
    """Percentile interval of the mean of ``values`` from :func:`cluster_bootstrap_means`.

    Returns
    -------
    (low, high) : floats in the units of ``values``

    Introduced in notebook 07.
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    means = cluster_bootstrap_means(values, clusters, n_resamples=n_resamples, seed=seed)
    alpha = (1.0 - confidence) / 2.0
    lo, hi = np.percentile(means, [100.0 * alpha, 100.0 * (1.0 - alpha)])
    return float(lo), float(hi)


def paired_bootstrap_ci(
    a: Sequence[float],
    b: Sequence[float],
    confidence: float = 0.95,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> tuple[float, float, float]:
    """Mean of ``a - b`` over paired episodes and its percentile-bootstrap interval.

    Returns
    -------
    (mean, low, high) : floats

    Introduced in notebook 06.
    """
    xa, xb = _as_array(a, "a"), _as_array(b, "b")
    if xa.shape != xb.shape:
        raise ValueError(f"a and b must pair up episode by episode, got {xa.size} vs {xb.size}")
    d = xa - xb
    lo, hi = bootstrap_ci(d, confidence=confidence, n_resamples=n_resamples, seed=seed)
    return float(d.mean()), lo, hi


@dataclass(frozen=True)
class Estimate:
    """A mean with its bootstrap interval, in percent. Introduced in notebook 06."""

    mean: float
    low: float
    high: float

    def fmt(self, digits: int = 1, interval: bool = True) -> str:
        """``"72.5 [66.0, 78.5]"`` (or just the mean)."""
        m = f"{self.mean:.{digits}f}"
        if not interval:
            return m
        return f"{m} [{self.low:.{digits}f}, {self.high:.{digits}f}]"

    def signed(self) -> str:
        """``"+3.2 [-1.0, +7.5]"``: a difference, signs always shown, one decimal."""
        return f"{self.mean:+.1f} [{self.low:+.1f}, {self.high:+.1f}]"

    def interval(self) -> str:
        """``"[-1.0, +7.5]"``: a difference's interval alone, signs shown, one decimal."""
        return f"[{self.low:+.1f}, {self.high:+.1f}]"


@dataclass(frozen=True)
class Summary:
    """N and the four metrics of one configuration (percent, with 95% intervals).

    Introduced in notebook 06.
    """

    n: int
    metrics: dict[str, Estimate]

    def __getitem__(self, key: str) -> Estimate:
        return self.metrics[key]


def summarize(
    lines: Sequence[dict[str, Any]],
    confidence: float = 0.95,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> Summary:
    """SR and SPL at 1.0 m and 0.1 m (percent) with bootstrap intervals.

    Parameters
    ----------
    lines : result lines (see :mod:`t2nav.evaluation.runs.lines`)

    Introduced in notebook 06.
    """
    if not lines:
        raise ValueError("lines is empty: no episodes to summarise")
    out = {}
    for field, _ in METRICS:
        vals = np.array([float(ln[field]) for ln in lines]) * 100.0
        lo, hi = bootstrap_ci(vals, confidence=confidence, n_resamples=n_resamples, seed=seed)
        out[field] = Estimate(float(vals.mean()), lo, hi)
    return Summary(n=len(lines), metrics=out)


def paired_difference(
    lines_a: Sequence[dict[str, Any]],
    lines_b: Sequence[dict[str, Any]],
    field: str,
    confidence: float = 0.95,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> Estimate:
    """``a - b`` of ``field`` (percent) on the episodes both runs share, paired by key.

    Introduced in notebook 06.
    """
    by_id = {line_key(ln): ln for ln in lines_b}
    common = [ln for ln in lines_a if line_key(ln) in by_id]
    if not common:
        raise ValueError("lines_a and lines_b share no episodes")
    a = [100.0 * float(ln[field]) for ln in common]
    b = [100.0 * float(by_id[line_key(ln)][field]) for ln in common]
    m, lo, hi = paired_bootstrap_ci(a, b, confidence, n_resamples, seed)
    return Estimate(m, lo, hi)


def paired_values(
    lines_a: Sequence[dict[str, Any]], lines_b: Sequence[dict[str, Any]], field: str
) -> tuple[np.ndarray, list[str]]:
    """``(a - b of field in percent, each pair's house)`` on the episodes both runs share.

    Returns
    -------
    d : (n,) float, percent points, in the order of ``lines_a``
    houses : n ``scene_id`` strings

    Introduced in notebook 07.
    """
    by_id = {line_key(ln): ln for ln in lines_b}
    common = [ln for ln in lines_a if line_key(ln) in by_id]
    if not common:
        raise ValueError("lines_a and lines_b share no episodes")
    d = [100.0 * (float(ln[field]) - float(by_id[line_key(ln)][field])) for ln in common]
    return np.asarray(d, dtype=np.float64), [str(ln["scene_id"]) for ln in common]


@dataclass(frozen=True)
class ClusteredDifference:
    """A paired Δ (percent points) with its house-level and episode-level intervals.

    Introduced in notebook 07.
    """

    houses: Estimate
    episodes: Estimate
    n: int
    n_houses: int


def clustered_difference(
    lines_a: Sequence[dict[str, Any]],
    lines_b: Sequence[dict[str, Any]],
    field: str,
    confidence: float = 0.95,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> ClusteredDifference:
    """``a - b`` of ``field`` (percent), paired by key, with intervals over houses and episodes.

    The house-level interval resamples ``scene_id`` clusters of the paired differences
    (:func:`cluster_bootstrap_ci`); the episode-level one is :func:`paired_difference`'s.

    Introduced in notebook 07.
    """
    d, houses = paired_values(lines_a, lines_b, field)
    lo, hi = cluster_bootstrap_ci(d, houses, confidence, n_resamples, seed)
    e_lo, e_hi = bootstrap_ci(d, confidence, n_resamples, seed)
    m = float(d.mean())
    return ClusteredDifference(
        Estimate(m, lo, hi), Estimate(m, e_lo, e_hi), int(d.size), len(set(houses))
    )
