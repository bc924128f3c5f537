"""The combined score: a logistic regression over the candidates, fitted on one half of the
houses and judged on the other.

Features are standardised with the fitting half's mean and spread; the model is fitted by
Newton's method (iteratively reweighted least squares) with a small ridge penalty
(``l2``) on the weights, so that it is defined when a feature separates the half perfectly.
The label is 1 for ``true`` pairs and 0 for ``twin`` and ``other`` pairs. Each half is held
out once, and both held-out halves' AUCs are reported.

Introduced in notebook 04.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Logistic", "fit_logistic"]


@dataclass(frozen=True)
class Logistic:
    """A fitted logistic model on standardised features.

    Attributes
    ----------
    names : feature names, in column order
    mean, scale : (d,) float, the standardisation
    weights : (d,) float, bias : float

    Introduced in notebook 04.
    """

    names: tuple[str, ...]
    mean: np.ndarray
    scale: np.ndarray
    weights: np.ndarray
    bias: float

    def decision(self, X) -> np.ndarray:
        """(n,) log-odds of the rows of ``X`` (n, d)."""
        Z = (np.asarray(X, dtype=float) - self.mean) / self.scale
        return Z @ self.weights + self.bias

    def to_dict(self) -> dict:
        """JSON-friendly weights per feature (on standardised features)."""
        return {
            "bias": round(float(self.bias), 4),
            "weights": {n: round(float(w), 4) for n, w in zip(self.names, self.weights)},
            "mean": {n: round(float(m), 4) for n, m in zip(self.names, self.mean)},
            "scale": {n: round(float(s), 4) for n, s in zip(self.names, self.scale)},
        }


def fit_logistic(X, y, names, l2: float = 1e-2, iters: int = 50) -> Logistic:
    """Fit a ridge-penalised logistic regression of ``y`` (n,) in {0, 1} on ``X`` (n, d).

    Introduced in notebook 04.
    """
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    if X.ndim != 2 or len(X) != len(y) or X.shape[1] != len(names):
        raise ValueError(f"fit_logistic: X {X.shape}, y {y.shape} and {len(names)} names differ")
    if not set(np.unique(y)) <= {0.0, 1.0} or len(np.unique(y)) < 2:
        raise ValueError("fit_logistic: y must hold both 0 and 1")
    mean = X.mean(0)
    scale = np.where(X.std(0) > 1e-12, X.std(0), 1.0)
    Z = np.hstack([(X - mean) / scale, np.ones((len(X), 1))])
    w = np.zeros(Z.shape[1])
    pen = np.full(Z.shape[1], l2 * len(X))
    pen[-1] = 0.0
    for _ in range(iters):
        p = 1.0 / (1.0 + np.exp(-np.clip(Z @ w, -30, 30)))
        g = Z.T @ (p - y) + pen * w
        Hs = (Z * (p * (1 - p))[:, None]).T @ Z + np.diag(pen + 1e-9)
        step = np.linalg.solve(Hs, g)
        w -= step
        if np.max(np.abs(step)) < 1e-8:
            break
    return Logistic(tuple(names), mean, scale, w[:-1], float(w[-1]))
