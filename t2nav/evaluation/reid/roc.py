"""ROC curves and AUC of a score separating positive pairs from negative ones, and a figure.

Introduced in notebook 04.
"""

from __future__ import annotations

import numpy as np

__all__ = ["auc", "paired_wins", "plot_roc", "roc_curve"]


def _check(pos, neg) -> tuple[np.ndarray, np.ndarray]:
    p, n = np.asarray(pos, dtype=float).ravel(), np.asarray(neg, dtype=float).ravel()
    if len(p) == 0 or len(n) == 0:
        raise ValueError(f"ROC needs positives and negatives, got {len(p)} and {len(n)}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(n))):
        raise ValueError("ROC scores must be finite")
    return p, n


def auc(pos, neg) -> float:
    """Area under the ROC: P(score of a positive > score of a negative), ties counted half.

    ``pos`` (n,), ``neg`` (m,) float scores. Introduced in notebook 04.
    """
    p, n = _check(pos, neg)
    greater = (p[:, None] > n[None, :]).sum()
    ties = (p[:, None] == n[None, :]).sum()
    return float((greater + 0.5 * ties) / (len(p) * len(n)))


def roc_curve(pos, neg) -> tuple[np.ndarray, np.ndarray]:
    """(fpr, tpr) of every threshold, from (0, 0) to (1, 1), each (k,) float.

    Introduced in notebook 04.
    """
    p, n = _check(pos, neg)
    thr = np.unique(np.concatenate([p, n]))[::-1]
    tpr = np.array([0.0] + [float((p >= t).mean()) for t in thr])
    fpr = np.array([0.0] + [float((n >= t).mean()) for t in thr])
    return fpr, tpr


def paired_wins(pos: dict, neg: dict) -> float:
    """Share of common keys (goal images) where the positive scores above the negative
    (ties half); NaN without common keys. Introduced in notebook 04."""
    keys = sorted(set(pos) & set(neg))
    if not keys:
        return float("nan")
    w = [1.0 if pos[k] > neg[k] else 0.5 if pos[k] == neg[k] else 0.0 for k in keys]
    return float(np.mean(w))


def plot_roc(report: dict, against: str = "twin", names=None, ax=None):
    """ROC curves of a ``t2nav reid measure`` report (``report["roc"]``), goal against
    ``against`` ("twin" or "other"), one line per candidate, AUC in the legend.

    Introduced in notebook 04.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 4.5))
    curves = report["roc"][against]
    for name in names or sorted(curves):
        c = curves[name]
        ax.plot(c["fpr"], c["tpr"], label=f"{name} ({c['auc']:.2f})")
    ax.plot([0, 1], [0, 1], color="grey", lw=0.8, ls=":")
    ax.set_xlabel(f"false positive rate (goal vs {against})")
    ax.set_ylabel("true positive rate")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="lower right")
    return ax
