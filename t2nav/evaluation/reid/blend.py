"""The adopted score's weight and ramp, fitted on train pairs as the agent will use them.

The agent blends a re-identification score into a verified candidate's score
(:func:`t2nav.graphs.scores.candidate_scores`):
``(1 - w_reid) * baseline + w_reid * ramp(reid, reid_lo, reid_hi)``. This module picks
``(w_reid, reid_lo, reid_hi)`` on a grid (``w_reid`` in steps of 0.05; ``reid_lo`` /
``reid_hi`` among the 5th, 10th, ..., 95th percentiles of the candidate's train scores) to
maximise the mean of the two AUCs (goal against twin, goal against other) over the pairs
where the baseline found the instance (only those reach the verifier). The choice is made
on each half of the houses and judged on the other, then made on all of train (the values
shipped in ``MatchingConfig``).

Introduced in notebook 04.
"""

from __future__ import annotations

import numpy as np

from t2nav.evaluation.reid.roc import auc

__all__ = ["blend_scores", "fit_blend"]


def blend_scores(base, reid, w: float, lo: float, hi: float) -> np.ndarray:
    """``(1 - w) * base + w * ramp(reid, lo, hi)`` for (n,) arrays. Introduced in notebook 04."""
    r = np.clip((np.asarray(reid, float) - lo) / (hi - lo), 0.0, 1.0)
    return (1.0 - w) * np.asarray(base, float) + w * r


def _aucs(rows, name, w, lo, hi) -> dict:
    base = np.array([r["scores"]["baseline"] for r in rows])
    reid = np.array([r["scores"][name] for r in rows])
    s = blend_scores(base, reid, w, lo, hi)
    kind = np.array([r["kind"] for r in rows])
    out = {}
    for against in ("twin", "other"):
        pos, neg = s[kind == "true"], s[kind == against]
        out[against] = auc(pos, neg) if len(pos) and len(neg) else float("nan")
    return out


def _search(rows, name) -> tuple[float, float, float, dict]:
    vals = np.array([r["scores"][name] for r in rows], float)
    qs = np.unique(np.percentile(vals, np.arange(5, 100, 5)))
    a0 = _aucs(rows, name, 0.0, 0.0, 1.0)
    best = (float(np.nanmean([a0["twin"], a0["other"]])), 0.0, 0.0, 1.0, a0)
    for w in np.round(np.arange(0.0, 1.0001, 0.05), 2):
        for i, lo in enumerate(qs):
            for hi in qs[i + 1 :]:
                a = _aucs(rows, name, float(w), float(lo), float(hi))
                obj = float(np.nanmean([a["twin"], a["other"]]))
                if obj > best[0] + 1e-12:
                    best = (obj, float(w), float(lo), float(hi), a)
                if w == 0.0:
                    break  # the ramp does not matter without weight
    return best[1], best[2], best[3], best[4]


def fit_blend(rows: list[dict], name: str) -> dict:
    """The weight and ramp of candidate ``name`` beside the baseline, with held-out checks.

    Returns
    -------
    dict: ``all`` (w_reid, reid_lo, reid_hi and their train AUCs), ``held_out_0`` /
    ``held_out_1`` (fitted on the other half, AUCs on this one, and the baseline's AUCs on
    this one for comparison).

    Introduced in notebook 04.
    """
    found = [r for r in rows if r.get("found", True)]
    out = {"candidate": name, "n_found": len(found)}
    w, lo, hi, a = _search(found, name)
    out["all"] = {
        "w_reid": w,
        "reid_lo": round(lo, 4),
        "reid_hi": round(hi, 4),
        "auc": a,
        "baseline_auc": _aucs(found, name, 0.0, 0.0, 1.0),
    }
    for held in (0, 1):
        fit = [r for r in found if r["half"] != held]
        test = [r for r in found if r["half"] == held]
        w, lo, hi, _ = _search(fit, name)
        out[f"held_out_{held}"] = {
            "w_reid": w,
            "reid_lo": round(lo, 4),
            "reid_hi": round(hi, 4),
            "auc": _aucs(test, name, w, lo, hi),
            "baseline_auc": _aucs(test, name, 0.0, 0.0, 1.0),
        }
    return out
