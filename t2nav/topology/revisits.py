"""Ground-truth revisits: where a trajectory really closed a loop (for measuring TSLC).

The loop detector never sees these: they are computed after an episode from the world's
positions (``EpisodeRecord.positions``) and used only to score detections (calibration on
train, ``module_effects`` through :mod:`t2nav.evaluation.metrics.loops`, which uses these
definitions and constants, so calibration and evaluation score detections alike).

Definition (documented choice)
------------------------------
Step ``t`` is a **true revisit** when the agent is within ``r`` (1.0 m) of the position of an
earlier step ``s <= t - k`` (``k`` = 30 steps) and, between ``s`` and ``t``, it was farther
than ``away`` (2.0 m) from that position. The excursion rule keeps an agent turning or
dithering on the spot from "revisiting" its own recent past.

A detector decides only at signature steps; the decision at step ``t`` is scored against
the revisits since the previous decision, ``(t - window, t]`` (:func:`decision_labels`, with
``window`` = the signature interval ``TSLCConfig.interval_steps``, 10 steps).

That label is **lenient**: it ignores which stored place the detector matched. A detection is
**strictly** true (:func:`strict_labels`) only when the place it matched (the position of its
matched signature's step) lies within ``r`` (the same 1.0 m return radius, the success
distance) of a revisit step in its window; a mask restricts the revisits that count (the
evaluation counts only those made while exploring, so that purposeful returns to a candidate
are not loops to detect). :func:`strict_pr_counts` scores decisions that way.

Introduced in notebook 03.
"""

from __future__ import annotations

import numpy as np

from t2nav.topology.config import TSLCConfig

__all__ = [
    "AWAY_M",
    "MIN_GAP_STEPS",
    "REVISIT_RADIUS_M",
    "decision_labels",
    "pr_counts",
    "pr_summary",
    "strict_labels",
    "strict_pr_counts",
    "true_revisits",
]

#: Return radius r, metres (horizontal); the success radius, 1.0 m.
REVISIT_RADIUS_M = 1.0
#: The earlier visit is at least k steps before the return.
MIN_GAP_STEPS = 30
#: In between, the agent was farther than this from the earlier place, metres.
AWAY_M = 2.0


def true_revisits(
    positions_xz, r: float = REVISIT_RADIUS_M, k: int = MIN_GAP_STEPS, away: float = AWAY_M
) -> np.ndarray:
    """Which steps are true revisits.

    Parameters
    ----------
    positions_xz : (T, 2) float array, ground-plane positions in metres, one per step
    r : float, return radius, metres
    k : int, the earlier visit is at least this many steps back
    away : float, the agent must have been farther than this from it in between, metres

    Returns
    -------
    (T,) bool array.

    Introduced in notebook 03.
    """
    p = np.asarray(positions_xz, dtype=np.float64).reshape(-1, 2)
    n = len(p)
    out = np.zeros(n, dtype=bool)
    if n <= k:
        return out
    d = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(-1))  # (T, T) metres
    idx = np.arange(n)
    far = (d > away) & (idx[None, :] > idx[:, None])  # far[s, u]: u after s and away from p_s
    first_away = np.where(far.any(axis=1), far.argmax(axis=1), n)  # (T,) first such u per s
    # pair (s, t): s <= t - k, close, and the excursion happened strictly before t
    ok = (idx[:, None] <= idx[None, :] - k) & (d <= r) & (first_away[:, None] < idx[None, :])
    out[:] = ok.any(axis=0)
    return out


def decision_labels(revisits, steps, window: int = TSLCConfig.interval_steps) -> np.ndarray:
    """Ground truth of each decision: a revisit happened in ``(t - window, t]``.

    Parameters
    ----------
    revisits : (T,) bool array from :func:`true_revisits`
    steps : (n,) int array, the steps at which the detector decided
    window : int, steps since the previous decision (default the signature interval of
        :class:`~t2nav.topology.config.TSLCConfig`)

    Returns
    -------
    (n,) bool array.

    Introduced in notebook 03.
    """
    rv = np.asarray(revisits, dtype=bool)
    c = np.concatenate([[0], np.cumsum(rv)])
    t = np.clip(np.asarray(steps, dtype=int), -1, len(rv) - 1)
    lo = np.clip(t - window + 1, 0, len(rv))
    return (c[t + 1] - c[lo]) > 0


def pr_counts(detected, labels) -> dict[str, int]:
    """True / false positives and false negatives of decisions against their labels.

    ``detected`` and ``labels`` are (n,) bool arrays; returns ``{"tp", "fp", "fn", "n"}``.

    Introduced in notebook 03.
    """
    det = np.asarray(detected, dtype=bool)
    lab = np.asarray(labels, dtype=bool)
    return {
        "tp": int((det & lab).sum()),
        "fp": int((det & ~lab).sum()),
        "fn": int((~det & lab).sum()),
        "n": int(det.size),
    }


def pr_summary(counts: dict[str, int]) -> dict[str, float | None]:
    """Precision, recall and F1 of summed :func:`pr_counts` (None where undefined).

    Introduced in notebook 03.
    """
    tp, fp, fn = counts["tp"], counts["fp"], counts["fn"]
    p = tp / (tp + fp) if tp + fp else None
    rc = tp / (tp + fn) if tp + fn else None
    f1 = 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else None
    return {"precision": p, "recall": rc, "f1": f1}


def strict_labels(
    revisits,
    positions_xz,
    steps,
    matched_steps,
    window: int = TSLCConfig.interval_steps,
    r: float = REVISIT_RADIUS_M,
) -> np.ndarray:
    """Strict truth of each detection: a revisit step ``u`` in ``(t - window, t]`` lies within
    ``r`` of the matched place ``positions_xz[m]``.

    Parameters
    ----------
    revisits : (T,) bool array, the revisit steps that count (e.g. exploring ones only)
    positions_xz : (T, 2) float array, ground-plane positions, metres
    steps : (n,) int array, detection steps ``t``
    matched_steps : (n,) int array, steps ``m`` of the matched signatures (-1: none)
    window : int, steps since the previous decision
    r : float, metres

    Returns
    -------
    (n,) bool array.

    Introduced in notebook 03.
    """
    rv = np.asarray(revisits, dtype=bool)
    p = np.asarray(positions_xz, dtype=np.float64).reshape(-1, 2)
    if len(p) != len(rv):
        raise ValueError(f"strict_labels: {len(rv)} revisit flags but {len(p)} positions")
    t = np.asarray(steps, dtype=int).reshape(-1)
    m = np.asarray(matched_steps, dtype=int).reshape(-1)
    if t.shape != m.shape:
        raise ValueError(f"strict_labels: {t.size} steps but {m.size} matched steps")
    out = np.zeros(t.size, dtype=bool)
    for i, (ti, mi) in enumerate(zip(t, m)):
        if not 0 <= mi < len(p):
            continue
        hi = min(int(ti), len(rv) - 1)
        u = np.arange(max(hi - window + 1, 0), hi + 1)
        u = u[rv[u]]
        out[i] = bool(u.size) and bool((np.hypot(*(p[u] - p[mi]).T) <= r).any())
    return out


def strict_pr_counts(detected, strict, labels) -> dict[str, int]:
    """Counts of decisions scored strictly: true positives detect with a strict label
    (:func:`strict_labels`), false positives detect without one, false negatives are
    windows with a revisit (``labels``, :func:`decision_labels`) not strictly detected.

    ``detected``, ``strict`` and ``labels`` are (n,) bool arrays; returns
    ``{"tp", "fp", "fn", "n"}`` as :func:`pr_counts`.

    Introduced in notebook 03.
    """
    det = np.asarray(detected, dtype=bool)
    hit = det & np.asarray(strict, dtype=bool)
    lab = np.asarray(labels, dtype=bool)
    return {
        "tp": int(hit.sum()),
        "fp": int((det & ~hit).sum()),
        "fn": int((lab & ~hit).sum()),
        "n": int(det.size),
    }
