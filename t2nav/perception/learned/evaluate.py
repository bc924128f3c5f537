"""Evaluate a detector on rendered frames of a split's houses: AP50, precision, recall, bins.

:func:`evaluate` renders ``frames_per_house`` frames of each house with the agent's camera
(:mod:`~t2nav.perception.learned.dataset`, ``frame_seed`` 1 so the poses differ from
training's), runs the detector with a low score threshold (0.05, so that AP sees the whole
precision-recall curve) and reports, following :mod:`~t2nav.perception.learned.metrics`:

- per category: AP50, precision and recall at the detector's operating threshold, counts;
- per object-size bin (:data:`SIZE_BINS`, share of the frame) and distance bin
  (:data:`DISTANCE_BINS`, median mask depth): mAP50 over categories, precision, recall;
- the class-agnostic confusion matrix at the operating threshold.

The ground truth is the id pass of the renderer; it is read here, never by the detector.

Introduced in notebook 04.
"""

from __future__ import annotations

import math

import numpy as np

from t2nav.perception.learned.config import DataConfig
from t2nav.perception.learned.dataset import FrameSet, render_frames, vocabulary
from t2nav.perception.learned.metrics import (
    average_precision,
    confusion_matrix,
    mask_iou,
    match_frame,
)
from t2nav.worlds.generate import SPLITS

__all__ = [
    "DISTANCE_BINS",
    "SIZE_BINS",
    "THRESHOLD_GRID",
    "best_threshold",
    "evaluate",
    "evaluate_frames",
    "format_report",
    "split_seeds",
]

#: (name, low, high) of the object-size bins, as a share of the frame's pixels.
SIZE_BINS = (("small <0.5%", 0.0, 0.005), ("medium 0.5-3%", 0.005, 0.03), ("large >3%", 0.03, 1.01))
#: (name, low, high) of the distance bins, median mask depth in metres.
DISTANCE_BINS = (
    ("<1.5 m", 0.0, 1.5),
    ("1.5-3 m", 1.5, 3.0),
    ("3-5 m", 3.0, 5.0),
    (">5 m", 5.0, math.inf),
)


#: Score thresholds of the precision / recall sweep (``report["sweep"]``).
THRESHOLD_GRID = tuple(round(0.05 * k, 2) for k in range(1, 19))


def best_threshold(rep: dict) -> float:
    """The sweep's score threshold of highest pooled F1 (the lowest one on ties).

    Used on held-out *train* houses only (never val). Introduced in notebook 04.
    """
    best = max(rep["sweep"], key=lambda r: (round(r["f1"], 6), -r["threshold"]))
    return float(best["threshold"])


def split_seeds(split: str) -> tuple[int, ...]:
    """House seeds of a named split (:data:`t2nav.worlds.generate.SPLITS`) or of a range
    ``"a:b"`` (seeds a..b-1). Introduced in notebook 04."""
    if split in SPLITS:
        return tuple(SPLITS[split].seeds)
    if ":" in split:
        a, b = split.split(":", 1)
        if a.isdigit() and b.isdigit() and int(b) > int(a):
            return tuple(range(int(a), int(b)))
    raise ValueError(f"split {split!r}: expected one of {sorted(SPLITS)} or a seed range 'a:b'")


def _bin(value: float, bins) -> int:
    return next((i for i, (_, lo, hi) in enumerate(bins) if lo <= value < hi), len(bins) - 1)


def _attrs(mask: np.ndarray, depth: np.ndarray) -> tuple[int, int]:
    d = depth[mask & (depth > 0)]
    dist = float(np.median(d)) if len(d) else math.inf
    return _bin(mask.mean(), SIZE_BINS), _bin(dist, DISTANCE_BINS)


def _collect(dets_per_frame, frames: FrameSet, min_pixels: int, op: float):
    preds, gts, pairs = [], [], []
    cats = frames.categories
    for f, dets in enumerate(dets_per_frame):
        inst, sem, depth = frames.inst[f], frames.sem[f], frames.depth[f].astype(np.float32)
        ks = [k for k in np.unique(inst) if k > 0]
        gmask = np.stack([inst == k for k in ks]) if ks else np.zeros((0,) + inst.shape, bool)
        glab = [cats[int(sem[m].max()) - 1] for m in gmask]
        gign = [bool(m.sum() < min_pixels) for m in gmask]
        gatt = [_attrs(m, depth) for m in gmask]
        pmask = np.stack([d.mask for d in dets]) if dets else np.zeros((0,) + inst.shape, bool)
        plab, psc = [d.label for d in dets], [d.score for d in dets]
        iou = mask_iou(pmask, gmask)
        pm, gm = match_frame(plab, psc, iou, glab, gign)
        for i, d in enumerate(dets):
            j = pm[i]
            if j >= 0 and gign[j]:
                continue
            att = gatt[j] if j >= 0 else _attrs(d.mask, depth)
            preds.append((d.label, d.score, j >= 0, att[0], att[1]))
        for j in range(len(ks)):
            if not gign[j]:
                gts.append((glab[j], gatt[j][0], gatt[j][1]))
        # class-agnostic matching for the confusion matrix
        used = set()
        for i in np.argsort(-np.asarray(psc, dtype=float), kind="stable"):
            if psc[i] < op:
                continue
            cand = [j for j in range(len(ks)) if j not in used and iou[i, j] >= 0.5]
            if not cand:
                pairs.append(("background", plab[i]))
                continue
            j = max(cand, key=lambda j: iou[i, j])
            used.add(j)
            if not gign[j]:
                pairs.append((glab[j], plab[i]))
        pairs += [(glab[j], "missed") for j in range(len(ks)) if j not in used and not gign[j]]
    return preds, gts, pairs


def _summary(preds, n_gt: int, op: float) -> dict:
    res = average_precision([p[1] for p in preds], [p[2] for p in preds], n_gt)
    keep = [p for p in preds if p[1] >= op]
    tp = sum(1 for p in keep if p[2])
    prec = tp / len(keep) if keep else float("nan")
    rec = tp / n_gt if n_gt else float("nan")
    return {"ap50": res["ap"], "precision": prec, "recall": rec, "n_gt": n_gt, "n_det": len(keep)}


def evaluate_frames(
    detector,
    frames: FrameSet,
    operating_threshold: float,
    min_pixels_fraction: float = 0.0015,
    batch: int = 8,
) -> dict:
    """The report of ``detector`` (with ``detect_batch`` or ``detect``) on ``frames``.

    Returns
    -------
    dict with ``per_category``, ``per_size``, ``per_distance`` (name -> dict of ``ap50``,
    ``precision``, ``recall``, ``n_gt``, ``n_det``), ``overall`` (mAP50 over categories with
    ground truth, pooled precision / recall), ``confusion`` (``rows``, ``cols``, ``counts``)

    Introduced in notebook 04.
    """
    dets = []
    for i in range(0, len(frames), batch):
        chunk = list(frames.rgb[i : i + batch])
        if hasattr(detector, "detect_batch"):
            dets += detector.detect_batch(chunk)
        else:
            dets += [detector.detect(f, None, None) for f in chunk]
    h, w = frames.rgb.shape[1:3]
    op = float(operating_threshold)
    preds, gts, pairs = _collect(dets, frames, max(int(min_pixels_fraction * h * w), 4), op)
    per_cat = {
        c: _summary([p for p in preds if p[0] == c], sum(g[0] == c for g in gts), op)
        for c in frames.categories
    }

    def binned(bins, axis):
        out = {}
        for b, (name, _, _) in enumerate(bins):
            sub = [p for p in preds if p[axis] == b]
            aps = [
                _summary(
                    [p for p in sub if p[0] == c],
                    sum(g[0] == c and g[axis - 2] == b for g in gts),
                    op,
                )["ap50"]
                for c in frames.categories
            ]
            s = _summary(sub, sum(g[axis - 2] == b for g in gts), op)
            s["ap50"] = float(np.nanmean(aps)) if not all(np.isnan(aps)) else float("nan")
            out[name] = s
        return out

    overall = _summary(preds, len(gts), op)
    sweep = []
    for t in THRESHOLD_GRID:  # pooled precision / recall / F1 against the score threshold
        q = _summary(preds, len(gts), float(t))
        f1 = 2 * q["precision"] * q["recall"] / max(q["precision"] + q["recall"], 1e-12)
        sweep.append(
            {
                "threshold": float(t),
                "precision": q["precision"],
                "recall": q["recall"],
                "f1": f1 if q["n_det"] and gts else 0.0,
            }
        )
    aps = [v["ap50"] for v in per_cat.values() if v["n_gt"] > 0]
    overall["ap50"] = float(np.mean(aps)) if aps else float("nan")
    counts, rows, cols = confusion_matrix(pairs, frames.categories)
    return {
        "overall": overall,
        "per_category": per_cat,
        "per_size": binned(SIZE_BINS, 3),
        "per_distance": binned(DISTANCE_BINS, 4),
        "frames": len(frames),
        "operating_threshold": op,
        "sweep": sweep,
        "confusion": {"rows": rows, "cols": cols, "counts": counts.tolist()},
    }


def evaluate(
    detector, seeds, frames_per_house: int = 24, frame_seed: int = 1, cache_dir=None, progress=None
) -> dict:
    """Render frames of houses ``seeds`` and evaluate a
    :class:`~t2nav.perception.learned.detector.LearnedDetector` on them.

    The detector should be built with ``score_threshold=0.05``; the operating threshold is
    the one of its checkpoint. Categories of the houses outside the detector's vocabulary
    count as background and are listed under ``unknown_categories``.

    Introduced in notebook 04.
    """
    cfg = DataConfig(
        seeds=tuple(int(s) for s in seeds),
        frames_per_house=int(frames_per_house),
        camera_jitter_fraction=0.0,
        frame_seed=int(frame_seed),
    )
    frames = render_frames(
        cfg, cache_dir=cache_dir, categories=detector.categories, progress=progress
    )
    op = getattr(detector, "operating_threshold", 0.3)
    rep = evaluate_frames(detector, frames, op)
    rep["houses"] = [int(s) for s in seeds]
    rep["unknown_categories"] = sorted(set(vocabulary(seeds)) - set(detector.categories))
    return rep


def _fmt(v) -> str:
    return "  n/a" if isinstance(v, float) and math.isnan(v) else f"{100 * v:5.1f}"


def format_report(rep: dict) -> str:
    """Plain-text tables of a report (percentages). Introduced in notebook 04."""
    lines = [f"{rep['frames']} frames, operating threshold {rep['operating_threshold']:.2f}"]
    for title, key in (
        ("category", "per_category"),
        ("object size", "per_size"),
        ("distance", "per_distance"),
    ):
        lines.append(f"\n{title:<16} AP50  prec   rec   n_gt  n_det")
        for name, s in list(rep[key].items()) + [("all", rep["overall"])]:
            lines.append(
                f"{name:<16}{_fmt(s['ap50'])} {_fmt(s['precision'])} "
                f"{_fmt(s['recall'])} {s['n_gt']:6d} {s['n_det']:6d}"
            )
    conf = rep["confusion"]
    width = max(len(c) for c in conf["cols"] + conf["rows"]) + 1
    lines.append("\nconfusion (rows: ground truth, columns: predicted)")
    lines.append(" " * width + "".join(f"{c[:7]:>8}" for c in conf["cols"]))
    for r, row in zip(conf["rows"], conf["counts"]):
        lines.append(f"{r:<{width}}" + "".join(f"{v:8d}" for v in row))
    return "\n".join(lines)
