"""Markdown and JSON files of a detector report (:func:`.evaluate.evaluate`).

:func:`write_report` writes both files of ``t2nav perception evaluate --out``: given
``name.md`` or ``name.json`` it writes ``name.json`` (the whole report, sorted keys) and
``name.md`` (tables in percent: per category, per object-size bin, per distance bin, the
confusion matrix, and the score-threshold sweep).

Introduced in notebook 04.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

__all__ = ["format_markdown", "write_report"]


def _pct(v) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{100 * v:.1f}"


def _table(title: str, rows: dict, overall: dict | None) -> list[str]:
    out = [
        f"| {title} | AP50 | precision | recall | n_gt | n_det |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    items = list(rows.items()) + ([("**all**", overall)] if overall is not None else [])
    for name, s in items:
        out.append(
            f"| {name} | {_pct(s['ap50'])} | {_pct(s['precision'])} | "
            f"{_pct(s['recall'])} | {s['n_gt']} | {s['n_det']} |"
        )
    return out + [""]


def format_markdown(rep: dict) -> str:
    """A report as markdown (percentages). Introduced in notebook 04."""
    info = rep.get("weights_info", {})
    lines = [
        f"# Learned detector on split `{rep.get('split', '?')}`",
        "",
        f"- weights: `{rep.get('weights', '?')}`"
        + (f" (sha256 `{rep['weights_sha256'][:16]}...`)" if rep.get("weights_sha256") else ""),
        f"- houses: {len(rep.get('houses', []))}, frames: {rep['frames']} (agent camera, "
        "160 x 120, hfov 79 deg, 0.88 m; ground truth from the id pass, which the detector "
        "never reads)",
        f"- operating score threshold: {rep['operating_threshold']:.2f} (set on held-out train "
        "houses); AP50 uses every detection above 0.05",
    ]
    if info.get("calibration"):
        c = info["calibration"]
        lines.append(f"- threshold calibration: houses {c['houses']}, F1 {c['f1']:.3f}")
    if info.get("train_seconds") is not None:
        minutes = info["train_seconds"] / 60
        lines.append(
            f"- training: {info.get('steps')} steps on {info.get('frames')} frames, "
            f"{minutes:.1f} min with {info.get('threads')} torch thread(s)"
        )
    if rep.get("unknown_categories"):
        lines.append(
            f"- categories outside the vocabulary (background): {rep['unknown_categories']}"
        )
    lines += [
        "",
        "mask AP50, precision and recall in percent; precision and recall at the "
        "operating threshold.",
        "",
    ]
    lines += ["## Per category", ""] + _table("category", rep["per_category"], rep["overall"])
    lines += ["## Per object size (share of the frame)", ""]
    lines += _table("size", rep["per_size"], None)
    lines += ["## Per distance (median mask depth)", ""]
    lines += _table("distance", rep["per_distance"], None)
    conf = rep["confusion"]
    lines += [
        "## Confusion matrix",
        "",
        "Rows: ground truth (`background`: detections matching no object); columns: "
        "predicted (`missed`: no detection with IoU >= 0.5); class-agnostic matching at "
        "the operating threshold.",
        "",
        "| | " + " | ".join(conf["cols"]) + " |",
        "|---|" + "---:|" * len(conf["cols"]),
    ]
    for r, row in zip(conf["rows"], conf["counts"]):
        lines.append(f"| {r} | " + " | ".join(str(v) for v in row) + " |")
    if rep.get("sweep"):
        lines += [
            "",
            "## Score-threshold sweep (pooled)",
            "",
            "| threshold | precision | recall | F1 |",
            "|---:|---:|---:|---:|",
        ]
        for s in rep["sweep"]:
            lines.append(
                f"| {s['threshold']:.2f} | {_pct(s['precision'])} | "
                f"{_pct(s['recall'])} | {_pct(s['f1'])} |"
            )
    return "\n".join(lines) + "\n"


def _finite(v):
    """``v`` with NaN floats replaced by None (strict JSON)."""
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    return None if isinstance(v, float) and math.isnan(v) else v


def write_report(rep: dict, out) -> tuple[Path, Path]:
    """Write ``rep`` as JSON and markdown beside each other; returns (json path, md path).

    Parameters
    ----------
    rep : dict, a report of :func:`~t2nav.perception.learned.evaluate.evaluate`
    out : path ending in ``.md`` or ``.json`` (any other suffix: both are appended)

    Introduced in notebook 04.
    """
    out = Path(out)
    stem = out.with_suffix("") if out.suffix in (".md", ".json") else out
    js, md = stem.with_name(stem.name + ".json"), stem.with_name(stem.name + ".md")
    js.parent.mkdir(parents=True, exist_ok=True)
    js.write_text(json.dumps(_finite(rep), indent=1, sort_keys=True) + "\n")
    md.write_text(format_markdown(rep))
    return js, md
