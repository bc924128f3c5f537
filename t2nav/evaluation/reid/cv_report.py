"""The blend cross-validation as a Markdown page and a figure (``data/reid/blend_cv.md``).

Introduced in notebook 04.
"""

from __future__ import annotations

from t2nav.evaluation.reid.cv import AGREE_SLOPE, AGREE_W

__all__ = ["cv_markdown", "plot_cv"]


def _ramp(c: dict) -> str:
    return f"{c['reid_lo']:g}-{c['reid_hi']:g}"


def _slope(c: dict) -> float:
    return c["w_reid"] / (c["reid_hi"] - c["reid_lo"])


def _fold_table(cv: dict) -> list[str]:
    lines = [
        "| fold | houses | held-out pairs (true / twin / other) | w_reid | ramp | slope | "
        "score on the other folds | held-out score | AUC twin | AUC other | baseline | "
        "shipped | adopted |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for f in cv["folds"]:
        n, h, i = f["n_test"], f["held_out"], f["fold"]
        lines.append(
            f"| {i} | {len(f['houses'])} | {n['true']} / {n['twin']} / {n['other']} | "
            f"{f['w_reid']:.2f} | {_ramp(f)} | {_slope(f):.4f} | {f['fit_score']:.4f} | "
            f"{h['score']:.4f} | {h['twin']:.4f} | {h['other']:.4f} | "
            f"{f['baseline']['score']:.4f} | {cv['shipped']['scores'][i]:.4f} | "
            f"{cv['adopted']['scores'][i]:.4f} |"
        )
    s = cv["spread"]
    for stat in ("min", "max", "std"):
        lines.append(
            f"| {stat} | | | {s['w_reid'][stat]:.2f} | lo {s['reid_lo'][stat]:.3g}, "
            f"hi {s['reid_hi'][stat]:.3g} | {s['slope'][stat]:.4f} | | "
            f"{s['held_out'][stat]:.4f} | | | | | |"
        )
    return lines


def _candidates(cv: dict) -> list[str]:
    k = cv["k"]
    head = " | ".join(f"fold {i}" for i in range(k))
    lines = [
        f"| candidate | w_reid | ramp | slope | {head} | mean | worst |",
        "|---|---|---|---|" + "---|" * k + "---|---|",
    ]
    named = [("shipped", cv["shipped"]), ("median of the fits", cv["median_fit"])]
    named += [(f"fit without fold {i}", c) for i, c in enumerate(cv["fold_fits"])]
    best = cv["adopted"].get("best")
    if best is not None:
        match = [c for c in cv["grid"] if all(c[key] == best[key] for key in best)]
        named.append(("best coarse mean", match[0]))
    named.append(("**adopted**", cv["adopted"]))
    for label, c in named:
        scores = " | ".join(f"{v:.4f}" for v in c["scores"])
        lines.append(
            f"| {label} | {c['w_reid']:.2f} | {_ramp(c)} | {_slope(c):.4f} | {scores} | "
            f"{c['mean']:.4f} | {c['worst']:.4f} |"
        )
    return lines


def cv_markdown(doc: dict) -> str:
    """``t2nav reid cv``'s JSON (``meta`` and ``cv``) as Markdown. Introduced in notebook 04."""
    meta, cv = doc["meta"], doc["cv"]
    a = cv["adopted"]
    lines = [
        f"# Re-identification blend: {cv['k']}-fold cross-validation grouped by house",
        "",
        f"`{meta['command']}` at commit `{meta['commit']}` (tree clean: {meta['tree_clean']}), "
        f"on `{meta['pairs']}` (split {meta['split']}, measured at `{meta['pairs_commit']}`): "
        f"candidate `{cv['candidate']}`, {cv['n_houses']} houses, {cv['n_found']} pairs the "
        "baseline found. Score: the mean of the AUCs goal vs twin and goal vs other "
        "(`t2nav.evaluation.reid.blend`'s fit criterion), on the held-out fold. Spread: "
        "min, max and standard deviation (ddof 1) over the folds.",
        "",
        *_fold_table(cv),
        "",
        "Held-out score of fixed candidates on every fold:",
        "",
        *_candidates(cv),
        "",
        f"Rule (`t2nav.evaluation.reid.cv`): the folds agree when their weights span at most "
        f"{AGREE_W:.2f} and their slopes a factor of at most {AGREE_SLOPE:g}; here the weights "
        f"span {a['w_span']:.2f} and the slopes a factor {a['slope_ratio']:.2f}, so they "
        f"{'agree' if a['agree'] else 'do not agree'}: {a['rule']}.",
    ]
    if not a["agree"]:
        b = a["best"]
        lines.append(
            f"Best coarse mean {a['best_mean']:.4f} (w_reid {b['w_reid']:.2f}, ramp "
            f"{_ramp(b)}), one standard error {a['best_se']:.4f}, floor {a['floor']:.4f}; "
            f"{a['n_within']} candidates within it, the flattest adopted."
        )
    sh = cv["shipped"]
    lines += [
        "",
        f"**Adopted: w_reid {a['w_reid']:.2f}, ramp {_ramp(a)} inliers** (mean held-out score "
        f"{a['mean']:.4f}, worst fold {a['worst']:.4f}; shipped {sh['w_reid']:.2f}, {_ramp(sh)}: "
        f"{sh['mean']:.4f}, worst {sh['worst']:.4f}).",
    ]
    return "\n".join(lines) + "\n"


def plot_cv(cv: dict, ax=None):
    """Held-out score against ``w_reid`` at the adopted ramp, one line per fold, the adopted
    weight marked. ``cv`` is the ``cv`` part of the JSON. Introduced in notebook 04."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 3.8))
    curves = cv["curves"]
    for f, scores in enumerate(curves["scores"]):
        ax.plot(curves["w"], scores, marker=".", lw=1, label=f"fold {f}")
    a = cv["adopted"]
    ax.axvline(a["w_reid"], color="k", lw=1, ls="--", label=f"adopted {a['w_reid']:.2f}")
    w0 = cv["shipped"]["w_reid"]
    ax.axvline(w0, color="grey", lw=1, ls=":", label=f"shipped {w0:.2f}")
    lo, hi = curves["ramp"]
    ax.set_xlabel(f"w_reid (ramp {lo:g}-{hi:g} inliers)")
    ax.set_ylabel("held-out score (mean AUC)")
    ax.legend(fontsize=7, loc="lower center", ncol=2)
    return ax
