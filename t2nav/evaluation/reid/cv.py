"""House-grouped k-fold cross-validation of the re-identification blend, and the rule that
adopts its weight and ramp (``t2nav reid cv``, ``data/reid/blend_cv.json``).

**Folds.** The houses (``scene_id``) of the pairs, sorted by name; house ``i`` goes to fold
``i % k``, and every pair goes to its house's fold, so no house is in two folds. For each
fold, :func:`~t2nav.evaluation.reid.blend.search_blend` fits ``(w_reid, reid_lo, reid_hi)``
on the other folds' pairs with the criterion of ``t2nav reid report`` (the mean of the AUCs
goal against twin and goal against other, over the pairs the baseline found); the held-out
fold is scored by the same criterion (:func:`held_out_score`).

**Flatter.** A blend's *reach* is ``w`` (the most its re-identification term moves a
candidate's score) and its *slope* ``w / (hi - lo)`` (the most it moves per inlier). Two
views' blended scores swap order against the baseline's only when their terms differ by more
than ``(1 - w)`` times their baseline difference, and the terms differ by at most
``min(w, slope * inlier difference)``; a lower reach or slope changes fewer decisions. Blend
A is *flatter* than B when ``w_A < w_B``, or ``w_A == w_B`` and ``slope_A < slope_B`` (a wider
ramp): :func:`flatness`.

**Adoption rule** (written before the folds were run on the train pairs):

1. The folds *agree* when their fitted weights span at most :data:`AGREE_W` (0.10, two steps
   of the weight grid) and their slopes at most a factor :data:`AGREE_SLOPE` (1.5). Then the
   adopted value is the median of the folds' fits, field by field.
2. Otherwise every candidate of a coarse grid (:data:`COARSE_W` x :data:`COARSE_RAMPS`, which
   holds the shipped 0.35 and 6-20) is scored on every held-out fold. The best candidate has
   the highest mean over the folds; the adopted value is the *flattest* candidate whose mean
   is at least the best's minus one standard error of the best's (its fold scores' standard
   deviation, ddof 1, over sqrt(k)): the one-standard-error rule, with flatness as the order
   of simplicity. Ties go to the higher mean, then the lower ``reid_lo``.

Introduced in notebook 04.
"""

from __future__ import annotations

import numpy as np

from t2nav.evaluation.reid.blend import blend_arrays, blend_aucs, objective, search_blend

__all__ = [
    "AGREE_SLOPE",
    "AGREE_W",
    "COARSE_RAMPS",
    "COARSE_W",
    "SHIPPED_V3",
    "adopt",
    "coarse_grid",
    "cross_validate",
    "flatness",
    "folds_agree",
    "held_out_score",
    "house_folds",
]

#: The blend that benchmark v3's shipped results ran with (w_reid, reid_lo, reid_hi): the fit on
#: all train pairs, before this cross-validation; every fold scores it for comparison.
SHIPPED_V3 = (0.35, 6.0, 20.0)
#: Largest span of the folds' weights that still counts as agreement.
AGREE_W = 0.10
#: Largest ratio of the folds' slopes (largest over smallest) that still counts as agreement.
AGREE_SLOPE = 1.5
#: The coarse grid's weights: 0, 0.05, ..., 1 (the fit's own steps).
COARSE_W = tuple(round(0.05 * i, 2) for i in range(21))
#: The coarse grid's ramps ``(reid_lo, reid_hi)`` in inliers.
COARSE_RAMPS = tuple(
    (float(lo), float(hi))
    for lo in (0, 3, 6, 9, 12)
    for hi in (12, 16, 20, 24, 28, 34, 40, 50)
    if lo < hi
)


def house_folds(rows: list[dict], k: int) -> dict[str, int]:
    """House (``scene_id``) -> fold in ``0..k-1``: sorted houses dealt in turn.

    Raises ValueError when ``k < 2`` or there are fewer houses than folds.
    Introduced in notebook 04.
    """
    houses = sorted({str(r["scene_id"]) for r in rows})
    if int(k) < 2 or int(k) > len(houses):
        raise ValueError(f"house_folds: folds must lie in [2, {len(houses)} houses], got {k!r}")
    return {h: i % int(k) for i, h in enumerate(houses)}


def held_out_score(rows: list[dict], name: str, w: float, lo: float, hi: float) -> dict:
    """The criterion of blend ``(w, lo, hi)`` of candidate ``name`` on ``rows``' found pairs.

    Returns ``{"score": mean of the two AUCs, "twin": AUC, "other": AUC}``.
    Introduced in notebook 04.
    """
    found = [r for r in rows if r.get("found", True)]
    a = blend_aucs(blend_arrays(found, name), float(w), float(lo), float(hi))
    return {"score": objective(a), "twin": a["twin"], "other": a["other"]}


def flatness(w: float, lo: float, hi: float) -> tuple[float, float]:
    """Sort key of flatness, ``(reach w, slope w / (hi - lo))``: smaller is flatter.

    Introduced in notebook 04.
    """
    return (round(float(w), 6), float(w) / (float(hi) - float(lo)))


def coarse_grid() -> list[tuple[float, float, float]]:
    """The candidates ``(w, lo, hi)`` of rule 2; weight 0 once (its ramp does nothing).

    Introduced in notebook 04.
    """
    out = [(0.0, 0.0, 1.0)]
    out += [(w, lo, hi) for w in COARSE_W if w > 0 for lo, hi in COARSE_RAMPS]
    return out


def folds_agree(fits: list[dict]) -> dict:
    """Whether the folds' fits agree (rule 1), with the spans it compares.

    ``fits``: dicts of ``w_reid``, ``reid_lo``, ``reid_hi``. Introduced in notebook 04.
    """
    w = np.array([f["w_reid"] for f in fits], float)
    slope = np.array([f["w_reid"] / (f["reid_hi"] - f["reid_lo"]) for f in fits], float)
    w_span = float(w.max() - w.min())
    if slope.max() == 0.0:
        ratio = 1.0  # every fold fitted weight 0: the same (no) blend
    elif slope.min() == 0.0:
        ratio = float("inf")
    else:
        ratio = float(slope.max() / slope.min())
    agree = w_span <= AGREE_W + 1e-9 and ratio <= AGREE_SLOPE + 1e-9
    return {"agree": bool(agree), "w_span": round(w_span, 4), "slope_ratio": round(ratio, 4)}


def adopt(fits: list[dict], grid: list[dict]) -> dict:
    """The adopted ``(w_reid, reid_lo, reid_hi)`` by the module's rule.

    ``fits``: the folds' fits; ``grid``: the coarse candidates, each with ``w_reid``,
    ``reid_lo``, ``reid_hi`` and ``scores`` (k,) held-out scores. Introduced in notebook 04.
    """
    check = folds_agree(fits)
    if check["agree"]:
        value = {
            key: float(np.median([f[key] for f in fits]))
            for key in ("w_reid", "reid_lo", "reid_hi")
        }
        value["w_reid"] = round(value["w_reid"], 2)
        return {**value, "rule": "median of the folds' fits (rule 1)", **check}
    means = [float(np.mean(c["scores"])) for c in grid]
    best = grid[int(np.argmax(means))]
    se = float(np.std(best["scores"], ddof=1) / np.sqrt(len(best["scores"])))
    floor = max(means) - se
    ok = [c for c, m in zip(grid, means) if m >= floor - 1e-12]
    key = lambda c: (  # noqa: E731
        flatness(c["w_reid"], c["reid_lo"], c["reid_hi"]),
        -float(np.mean(c["scores"])),
        c["reid_lo"],
    )
    pick = min(ok, key=key)
    return {
        "w_reid": pick["w_reid"],
        "reid_lo": pick["reid_lo"],
        "reid_hi": pick["reid_hi"],
        "rule": "flattest coarse candidate within one standard error of the best mean (rule 2)",
        **check,
        "best": {k: best[k] for k in ("w_reid", "reid_lo", "reid_hi")},
        "best_mean": round(max(means), 4),
        "best_se": round(se, 4),
        "floor": round(floor, 4),
        "n_within": len(ok),
    }


def _stats(values) -> dict:
    v = np.asarray(values, float)
    std = float(np.std(v, ddof=1)) if len(v) > 1 else 0.0
    return {"min": round(float(v.min()), 4), "max": round(float(v.max()), 4), "std": round(std, 4)}


def _fixed(tests: list[list[dict]], name: str, w: float, lo: float, hi: float) -> dict:
    per = [held_out_score(t, name, w, lo, hi) for t in tests]
    scores = [round(p["score"], 4) for p in per]
    return {
        "w_reid": w,
        "reid_lo": lo,
        "reid_hi": hi,
        "scores": scores,
        "twin": [round(p["twin"], 4) for p in per],
        "other": [round(p["other"], 4) for p in per],
        "mean": round(float(np.mean([p["score"] for p in per])), 4),
        "worst": min(scores),
    }


def cross_validate(rows, name: str = "dense", k: int = 5, shipped=SHIPPED_V3) -> dict:
    """The house-grouped CV of candidate ``name``'s blend and the value the rule adopts.

    Returns a dict: ``folds`` (houses, pair counts, the fit on the other folds and its
    held-out score), ``spread`` (min, max, std with ddof 1 of each fitted field and of the
    held-out score), ``grid`` (every coarse candidate's held-out scores), ``shipped``,
    ``median_fit``, ``adopted`` (with its scores), ``curves`` (held-out score against the
    weight per fold at the adopted ramp). Introduced in notebook 04.
    """
    assign = house_folds(rows, k)
    found = [r for r in rows if r.get("found", True)]
    tests = [[r for r in found if assign[str(r["scene_id"])] == f] for f in range(k)]
    folds, fits = [], []
    for f in range(k):
        fit_rows = [r for r in found if assign[str(r["scene_id"])] != f]
        w, lo, hi, train_aucs = search_blend(fit_rows, name)
        fit = {"w_reid": w, "reid_lo": round(lo, 4), "reid_hi": round(hi, 4)}
        fits.append(fit)
        test = held_out_score(tests[f], name, w, lo, hi)
        base = held_out_score(tests[f], name, 0.0, 0.0, 1.0)
        folds.append(
            {
                "fold": f,
                "houses": sorted(h for h, g in assign.items() if g == f),
                "n_fit": len(fit_rows),
                "n_test": {
                    kd: sum(r["kind"] == kd for r in tests[f]) for kd in ("true", "twin", "other")
                },
                **fit,
                "fit_score": round(objective(train_aucs), 4),
                "held_out": {key: round(v, 4) for key, v in test.items()},
                "baseline": {key: round(v, 4) for key, v in base.items()},
            }
        )
    spread = {key: _stats([f[key] for f in fits]) for key in ("w_reid", "reid_lo", "reid_hi")}
    spread["slope"] = _stats([f["w_reid"] / (f["reid_hi"] - f["reid_lo"]) for f in fits])
    spread["held_out"] = _stats([f["held_out"]["score"] for f in folds])
    grid = [_fixed(tests, name, *c) for c in coarse_grid()]
    adopted = adopt(fits, grid)
    a_w, a_lo, a_hi = adopted["w_reid"], adopted["reid_lo"], adopted["reid_hi"]
    median = {key: float(np.median([f[key] for f in fits])) for key in fits[0]}
    return {
        "candidate": name,
        "k": int(k),
        "n_found": len(found),
        "n_houses": len(assign),
        "folds": folds,
        "spread": spread,
        "grid": grid,
        "shipped": _fixed(tests, name, *map(float, shipped)),
        "median_fit": _fixed(tests, name, median["w_reid"], median["reid_lo"], median["reid_hi"]),
        "fold_fits": [_fixed(tests, name, f["w_reid"], f["reid_lo"], f["reid_hi"]) for f in fits],
        "adopted": {**adopted, **_fixed(tests, name, a_w, a_lo, a_hi)},
        "curves": {
            "ramp": [a_lo, a_hi],
            "w": list(COARSE_W),
            "scores": [
                [round(held_out_score(t, name, w, a_lo, a_hi)["score"], 4) for w in COARSE_W]
                for t in tests
            ],
        },
    }
