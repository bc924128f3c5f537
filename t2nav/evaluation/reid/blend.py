"""The adopted score's weight and ramp, fitted on train pairs as the agent will use them.

The agent blends a re-identification score into a verified candidate's score
(:func:`t2nav.graphs.scores.candidate_scores`):
``(1 - w_reid) * baseline + w_reid * ramp(reid, reid_lo, reid_hi)``. This module picks
``(w_reid, reid_lo, reid_hi)`` on a grid (``w_reid`` in steps of 0.05; ``reid_lo`` /
``reid_hi`` among the 5th, 10th, ..., 95th percentiles of the candidate's train scores) to
maximise the mean of the two AUCs (goal against twin, goal against other) over the pairs
where the baseline found the instance (only those reach the verifier). The choice is made
on each half of the houses and judged on the other, then made on all of train (the values
shipped in ``MatchingConfig`` until the house-grouped cross-validation of
:mod:`~t2nav.evaluation.reid.cv` replaced them).

Introduced in notebook 04.
"""

from __future__ import annotations

import numpy as np

from t2nav.evaluation.reid.roc import auc

__all__ = [
    "blend_arrays",
    "blend_aucs",
    "blend_scores",
    "fit_blend",
    "objective",
    "search_blend",
]


def blend_scores(base, reid, w: float, lo: float, hi: float) -> np.ndarray:
    """``(1 - w) * base + w * ramp(reid, lo, hi)`` for (n,) arrays. Introduced in notebook 04."""
    r = np.clip((np.asarray(reid, float) - lo) / (hi - lo), 0.0, 1.0)
    return (1.0 - w) * np.asarray(base, float) + w * r


def blend_arrays(rows, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(baseline, candidate ``name``, kind) of ``rows``, each (n,). Introduced in notebook 04."""
    base = np.array([r["scores"]["baseline"] for r in rows], float)
    reid = np.array([r["scores"][name] for r in rows], float)
    kind = np.array([r["kind"] for r in rows])
    return base, reid, kind


def blend_aucs(arrays, w: float, lo: float, hi: float) -> dict:
    """AUC of the blend, goal against ``twin`` and against ``other`` (NaN without negatives).

    ``arrays`` is :func:`blend_arrays`' triple. Introduced in notebook 04.
    """
    base, reid, kind = arrays
    s = blend_scores(base, reid, w, lo, hi)
    out = {}
    for against in ("twin", "other"):
        pos, neg = s[kind == "true"], s[kind == against]
        out[against] = auc(pos, neg) if len(pos) and len(neg) else float("nan")
    return out


def objective(a: dict) -> float:
    """The fit's criterion: the mean of the twin and other AUCs (NaN ignored).

    Introduced in notebook 04.
    """
    vals = [a["twin"], a["other"]]
    return float("nan") if all(np.isnan(vals)) else float(np.nanmean(vals))


def _aucs(rows, name, w, lo, hi) -> dict:
    return blend_aucs(blend_arrays(rows, name), w, lo, hi)


def search_blend(rows, name: str) -> tuple[float, float, float, dict]:
    """The grid's best ``(w_reid, reid_lo, reid_hi, aucs)`` on ``rows`` (see the module).

    Ties keep the first: the lowest weight, then the lowest ``reid_lo``, then ``reid_hi``.
    Introduced in notebook 04.
    """
    arrays = blend_arrays(rows, name)
    qs = np.unique(np.percentile(arrays[1], np.arange(5, 100, 5)))
    a0 = blend_aucs(arrays, 0.0, 0.0, 1.0)
    best = (objective(a0), 0.0, 0.0, 1.0, a0)
    for w in np.round(np.arange(0.0, 1.0001, 0.05), 2):
        for i, lo in enumerate(qs):
            for hi in qs[i + 1 :]:
                a = blend_aucs(arrays, float(w), float(lo), float(hi))
                obj = objective(a)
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
    w, lo, hi, a = search_blend(found, name)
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
        w, lo, hi, _ = search_blend(fit, name)
        out[f"held_out_{held}"] = {
            "w_reid": w,
            "reid_lo": round(lo, 4),
            "reid_hi": round(hi, 4),
            "auc": _aucs(test, name, w, lo, hi),
            "baseline_auc": _aucs(test, name, 0.0, 0.0, 1.0),
        }
    return out
