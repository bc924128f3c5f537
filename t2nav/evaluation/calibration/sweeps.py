"""The sweeps of ``t2nav calibrate``: the verify threshold and TSLC's settings, replayed.

From calibration runs at ``verify_score = inf`` (:mod:`t2nav.evaluation.calibration.episodes`),
exactly and without rerunning:

- **verify_score** (:func:`verify_rows`, :func:`choose_verify`): each threshold's outcome is
  replayed from the checks (:func:`t2nav.navigation.verification.replay_threshold`): success
  rate, SPL, stop kinds and precision / recall / F1 of the checks (positive = stopping there
  succeeds, within 1.0 m of the goal's view points). The chosen value maximises the mean
  success rate over the configurations (ties: F1, then the higher threshold).
- **TSLC** (``theta_w``, ``min_features``, ``exclude_recent_signatures``; :func:`tslc_rows`,
  :func:`choose_tslc`): the detector is replayed on each path up to the stop the chosen
  threshold gives (:mod:`t2nav.topology.sweep`; without TSLC the paths do not depend on its
  setting) and scored against ground-truth revisits (:mod:`t2nav.topology.revisits`: within
  1.0 m of a place visited >= 30 steps earlier after > 2 m away, counted over the steps since
  the previous signature); the paper's setting (theta_w 2.0, guards 0 / 0) is shown beside.
  Two truths (``truth``): ``"strict"`` (primary, issue 18) counts only revisits made while
  exploring, and a detection is true only when the place it matched lies within 1.0 m of such
  a revisit in its window (:func:`t2nav.topology.revisits.strict_labels`); ``"lenient"`` (the
  earlier truth) counts any revisit in the window. ``t2nav calibrate`` chooses on the strict
  truth and reports the lenient choice beside it.

Introduced in notebook 06.
"""

from __future__ import annotations

import itertools
from collections import defaultdict

import numpy as np

from t2nav.evaluation.calibration.stops import stop_outcome, stop_summary
from t2nav.navigation.verification import replay_threshold
from t2nav.topology.revisits import (
    decision_labels,
    pr_counts,
    pr_summary,
    strict_labels,
    strict_pr_counts,
)
from t2nav.topology.sweep import table_decisions

VERIFY_GRID = tuple(round(0.30 + 0.025 * i, 3) for i in range(27))  # 0.30 .. 0.95
THETA_GRID = (0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)
MIN_FEATURES_GRID = (0, 1, 2, 3)
EXCLUDE_GRID = (0, 3, 6, 9, 12)
PAPER_TSLC = (2.0, 0, 0)
F1_TOLERANCE = 0.02
SUCCESS_M = 1.0
TRUTHS = ("strict", "lenient")


def verify_rows(runs: list[dict]) -> list[dict]:
    """Outcome of each threshold of :data:`VERIFY_GRID` per configuration (and pooled).

    Introduced in notebook 06.
    """
    rows = []
    for tau in VERIFY_GRID:
        row: dict = {"verify_score": tau}
        for cfg in sorted({r["config"] for r in runs}) + ["all"]:
            rs = [r for r in runs if cfg in ("all", r["config"])]
            sr, spl, kinds, counts = [], [], defaultdict(int), {"tp": 0, "fp": 0, "fn": 0}
            outcomes = []
            for r in rs:
                out = stop_outcome(r, tau, SUCCESS_M)
                t, kind, ok = out["t"], out["kind"], out["success"]
                outcomes.append(out)
                kinds[kind] += 1
                sr.append(float(ok))
                length = r["path"][t] if t is not None else 0.0
                spl.append(float(ok) * r["d0"] / max(r["d0"], length, 1e-9))
                for _, s, fg, d in r["checks"]:
                    if not fg:
                        c = pr_counts([s >= tau], [d < SUCCESS_M])
                        for k in counts:
                            counts[k] += c[k]
            row[cfg] = {
                "sr": float(np.mean(sr)),
                "spl": float(np.mean(spl)),
                **dict(kinds),
                **counts,
                **pr_summary(counts),
                **stop_summary(outcomes),
            }
        rows.append(row)
    return rows


def _mean(row: dict, configs: list[str], metric: str) -> float:
    return round(float(np.mean([row[c][metric] for c in configs])), 9)


def best_row(rows: list[dict], configs: list[str], metric: str = "spl") -> dict:
    """The row with the best mean ``metric`` (``"spl"`` or ``"sr"``) over ``configs``; ties:
    the other metric's mean, F1 of the checks, then the higher threshold.

    Introduced in notebook 06.
    """
    if metric not in ("spl", "sr"):
        raise ValueError(f"metric must be 'spl' or 'sr', got {metric!r}")
    other = "sr" if metric == "spl" else "spl"

    def key(row):
        f1 = round(row["all"]["f1"] or 0.0, 9)
        return (_mean(row, configs, metric), _mean(row, configs, other), f1, row["verify_score"])

    return max(rows, key=key)


def choose_verify(rows: list[dict], configs: list[str], metric: str = "spl") -> float:
    """The threshold of :func:`best_row`: the best mean SPL by default, ``metric="sr"`` for
    the SR-optimal one.

    Introduced in notebook 06.
    """
    return best_row(rows, configs, metric)["verify_score"]


def tslc_rows(runs: list[dict], tau: float, interval: int, truth: str = "strict") -> list[dict]:
    """P / R / F1 of every TSLC setting on the trajectories up to the stop at ``tau``, against
    the ``truth`` of :data:`TRUTHS` (see the module docstring).

    Raises
    ------
    ValueError
        An unknown ``truth``, or ``"strict"`` on runs without positions and modes.

    Introduced in notebook 06.
    """
    if truth not in TRUTHS:
        raise ValueError(f"tslc_rows: truth must be one of {TRUTHS}, got {truth!r}")
    cut = []
    for r in runs:
        t, _, _ = replay_threshold(r["checks"], tau, SUCCESS_M)
        end = r["steps"] if t is None else t
        table = [row for row in r["table"] if row.step <= end]
        rv, xz = r["revisits"][: end + 1], None
        if truth == "strict":
            if r.get("xz") is None or r.get("exploring") is None:
                raise ValueError(
                    f"run {r.get('key')!r}: no positions / modes for the strict loop truth "
                    "(calibration lines written before issue 18); rerun t2nav calibrate"
                )
            rv = rv & r["exploring"][: end + 1]
            xz = r["xz"][: end + 1]
        cut.append((table, rv, xz))
    rows = []
    for theta, mf, ex in itertools.product(THETA_GRID, MIN_FEATURES_GRID, EXCLUDE_GRID):
        counts, fired, n_det = {"tp": 0, "fp": 0, "fn": 0, "n": 0}, 0, 0
        for table, rv, xz in cut:
            steps, det, matched = table_decisions(table, theta, mf, ex)
            labels = decision_labels(rv, steps, interval)
            if xz is None:
                c = pr_counts(det, labels)
            else:
                m_steps = np.array([table[j].step if j >= 0 else -1 for j in matched], dtype=int)
                strict = strict_labels(rv, xz, steps, m_steps, interval)
                c = strict_pr_counts(det, strict, labels)
            for k in counts:
                counts[k] += c[k]
            fired += int(det.any())
            n_det += int(det.sum())
        rows.append(
            {
                "theta_w": theta,
                "min_features": mf,
                "exclude_recent_signatures": ex,
                **counts,
                **pr_summary(counts),
                "detections": n_det,
                "episodes_fired": fired / max(len(cut), 1),
            }
        )
    return rows


def choose_tslc(rows: list[dict]) -> dict:
    """The TSLC setting to ship: among those with ``min_features >= 1`` (both diagrams must
    carry features, a requirement rather than a tunable), the ones within
    :data:`F1_TOLERANCE` of the best F1 (about its sampling error with a few hundred true
    revisits) are ties, and the tie closest to the paper's values wins, then the most precise.

    Introduced in notebook 06.
    """
    ok = [r for r in rows if r["min_features"] >= 1]
    best = max(r["f1"] or 0.0 for r in ok)

    def key(r):
        away = sum(a != b for a, b in zip(setting(r), PAPER_TSLC))
        return (-away, round(r["precision"] or 0.0, 9), round(r["f1"] or 0.0, 9))

    return max((r for r in ok if (r["f1"] or 0.0) >= best - F1_TOLERANCE), key=key)


def setting(r) -> tuple:
    """``(theta_w, min_features, exclude_recent_signatures)`` of a TSLC row.

    Introduced in notebook 06.
    """
    return (r["theta_w"], r["min_features"], r["exclude_recent_signatures"])
