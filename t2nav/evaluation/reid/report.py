"""The measurement's summary: AUC and ROC per candidate and the combined score, as JSON and
a Markdown table.

Goal against twin: positives are the ``true`` pairs, negatives the ``twin`` pairs; goal
against other: the ``other`` pairs. ``paired`` is the share of goal images whose true view
outscores its twin's (or other's) view. Counts (inliers) enter the combined score as
``log(1 + n)``. Two combined scores: ``combined`` over every candidate, and
``combined_agent`` over those the agent can compute from its own frames (no high-resolution
render); each is fitted on one half of the houses and judged on the other, both ways.

Introduced in notebook 04.
"""

from __future__ import annotations

import statistics

import numpy as np

from t2nav.evaluation.reid.blend import fit_blend
from t2nav.evaluation.reid.combine import fit_logistic
from t2nav.evaluation.reid.measure import CANDIDATES
from t2nav.evaluation.reid.roc import auc, paired_wins, roc_curve

__all__ = ["AGENT_CANDIDATES", "COMBINED_FEATURES", "markdown", "summarise"]

#: Candidates the agent can run (:mod:`t2nav.perception.reid.scorer`), each blended with
#: the baseline as the agent would (:mod:`~t2nav.evaluation.reid.blend`).
AGENT_CANDIDATES = ("place", "dense", "sift", "orb")
#: Features of the two combined scores.
COMBINED_FEATURES = {
    "combined": ("baseline", "place", "dense", "sift_hires", "orb_hires"),
    "combined_agent": ("baseline", "place", "dense", "sift", "orb"),
}
_COUNTS = {"dense", "sift", "orb", "akaze", "sift_hires", "orb_hires", "akaze_hires"}


def _feature(row: dict, name: str) -> float:
    v = float(row["scores"][name])
    return float(np.log1p(v)) if name in _COUNTS else v


def _against(rows, scores, against: str) -> dict:
    pos = [s for r, s in zip(rows, scores) if r["kind"] == "true"]
    neg = [s for r, s in zip(rows, scores) if r["kind"] == against]
    if not pos or not neg:
        return {"auc": float("nan"), "fpr": [], "tpr": []}
    fpr, tpr = roc_curve(pos, neg)
    key = lambda r: f"{r['goal_key']}/{r['goal_image']}"  # noqa: E731
    pw = paired_wins(
        {key(r): s for r, s in zip(rows, scores) if r["kind"] == "true"},
        {key(r): s for r, s in zip(rows, scores) if r["kind"] == against},
    )
    return {
        "auc": round(auc(pos, neg), 4),
        "paired": round(pw, 4),
        "fpr": [round(float(v), 4) for v in fpr],
        "tpr": [round(float(v), 4) for v in tpr],
    }


def _combined(rows, names) -> dict:
    out = {"features": list(names), "halves": {}}
    for held in (0, 1):
        fit = [r for r in rows if r["half"] != held and r["kind"] in ("true", "twin", "other")]
        test = [r for r in rows if r["half"] == held]
        X = [[_feature(r, n) for n in names] for r in fit]
        y = [1.0 if r["kind"] == "true" else 0.0 for r in fit]
        model = fit_logistic(X, y, names)
        s = model.decision([[_feature(r, n) for n in names] for r in test]).tolist()
        out["halves"][f"held_out_{held}"] = {
            "model": model.to_dict(),
            "n_fit": len(fit),
            "n_test": len(test),
            "twin": _against(test, s, "twin"),
            "other": _against(test, s, "other"),
        }
    return out


def summarise(rows: list[dict], meta: dict | None = None) -> dict:
    """The report of ``t2nav reid measure`` from its per-pair rows.

    Introduced in notebook 04.
    """
    counts = {k: sum(r["kind"] == k for r in rows) for k in ("true", "twin", "other")}
    roc = {"twin": {}, "other": {}}
    for name in CANDIDATES:
        s = [float(r["scores"][name]) for r in rows]
        for against in roc:
            roc[against][name] = _against(rows, s, against)
    cost = (
        {
            name: round(statistics.median(float(r["ms"][name]) for r in rows), 2)
            for name in rows[0]["ms"]
        }
        if rows
        else {}
    )
    goal_cost = {}
    if rows:
        goal_cost = {
            k: round(statistics.median(float(r["goal_ms"][k]) for r in rows), 2)
            for k in rows[0]["goal_ms"]
        }
    combined = {n: _combined(rows, f) for n, f in COMBINED_FEATURES.items()}
    return {
        "meta": dict(meta or {}),
        "counts": counts,
        "baseline_found": round(float(np.mean([r["found"] for r in rows])), 4) if rows else 0,
        "roc": roc,
        "combined": combined,
        "blend": {n: fit_blend(rows, n) for n in AGENT_CANDIDATES} if rows else {},
        "ms_per_call_median": cost,
        "goal_side_ms_median": goal_cost,
    }


def markdown(report: dict) -> str:
    """The report as a Markdown table: AUC (and paired wins) per candidate, CPU ms per call.

    Introduced in notebook 04.
    """
    c = report["counts"]
    lines = [
        f"Pairs: {c['true']} true, {c['twin']} twin, {c['other']} other.",
        "",
        "| candidate | AUC goal vs twin | paired | AUC goal vs other | paired | ms / call (CPU) |",
        "|---|---|---|---|---|---|",
    ]
    ms = report["ms_per_call_median"]
    for name, t in report["roc"]["twin"].items():
        o = report["roc"]["other"][name]
        cost = ms.get(name, ms.get(name.split("_")[0], float("nan")))
        lines.append(
            f"| {name} | {t['auc']:.3f} | {t.get('paired', float('nan')):.3f} | {o['auc']:.3f} | "
            f"{o.get('paired', float('nan')):.3f} | {cost:.1f} |"
        )
    for name, comb in report["combined"].items():
        for half, h in comb["halves"].items():
            lines.append(
                f"| {name} ({half}) | {h['twin']['auc']:.3f} | {h['twin']['paired']:.3f} | "
                f"{h['other']['auc']:.3f} | {h['other']['paired']:.3f} | - |"
            )
    lines += [
        "",
        "Blended with the baseline as the agent would (fitted on one half, AUC on the other; "
        "pairs the baseline found):",
        "",
        "| candidate | half | w_reid | ramp | AUC twin | baseline | AUC other | baseline |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, b in report.get("blend", {}).items():
        for half in ("held_out_0", "held_out_1", "all"):
            h = b[half]
            base = h.get("baseline_auc", {"twin": float("nan"), "other": float("nan")})
            lines.append(
                f"| {name} | {half} | {h['w_reid']:.2f} | {h['reid_lo']:.3g}-{h['reid_hi']:.3g} | "
                f"{h['auc']['twin']:.3f} | {base['twin']:.3f} | {h['auc']['other']:.3f} | "
                f"{base['other']:.3f} |"
            )
    return "\n".join(lines) + "\n"
