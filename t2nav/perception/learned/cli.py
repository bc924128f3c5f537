"""``t2nav perception train|evaluate``: train the learned detector, or measure it on a split.

Examples
--------
``t2nav perception train --preset full`` trains the shipped detector (see the README for its
time) into ``results/perception/full/detector.pt``; ``--preset fast`` is the seconds-long CI
run. ``t2nav perception evaluate --split val --weights results/perception/full/detector.pt``
prints AP50, precision and recall per category, size and distance bin, and the confusion
matrix, and with ``--out NAME.md`` writes them as ``NAME.json`` and ``NAME.md``.

Introduced in notebook 04.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from t2nav.core.paths import REPO_ROOT, RESULTS_DIR
from t2nav.data import file_sha256
from t2nav.perception.learned.config import PRESETS, preset
from t2nav.perception.learned.detector import DEFAULT_WEIGHTS, LearnedDetector
from t2nav.perception.learned.evaluate import evaluate, format_report, split_seeds
from t2nav.perception.learned.report import write_report
from t2nav.perception.learned.train import train

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="t2nav perception", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train the detector on train-house renders (resumable)")
    t.add_argument("--preset", choices=sorted(PRESETS), default="full")
    t.add_argument(
        "--out-dir", default=None, help="run folder (default results/perception/<preset>)"
    )
    t.add_argument("--steps", type=int, default=None, help="override the preset's step count")
    t.add_argument("--houses", type=int, default=None, help="use the first N train houses")
    t.add_argument("--threads", type=int, default=None, help="torch threads (preset: 2)")
    t.add_argument("--no-resume", action="store_true", help="ignore an existing last.pt")
    t.add_argument("--cache-dir", default=None, help="per-house frame cache folder")
    e = sub.add_parser("evaluate", help="AP50 / precision / recall of a detector on a split")
    e.add_argument("--split", default="val", help="a split name (ci, val, ...) or seeds 'a:b'")
    e.add_argument("--weights", default=None, help=f"detector file (default {DEFAULT_WEIGHTS})")
    e.add_argument("--frames-per-house", type=int, default=24)
    e.add_argument("--houses", type=int, default=None, help="only the split's first N houses")
    e.add_argument("--threads", type=int, default=1)
    e.add_argument("--out", default=None, help="write the report here as NAME.json + NAME.md")
    e.add_argument("--cache-dir", default=None, help="per-house frame cache folder")
    return ap


def _train(args) -> int:
    cfg = preset(args.preset)
    if args.out_dir is not None:
        cfg = dataclasses.replace(cfg, out_dir=args.out_dir)
    if args.steps is not None:
        cfg = dataclasses.replace(cfg, steps=int(args.steps))
    if args.threads is not None:
        cfg = dataclasses.replace(cfg, threads=int(args.threads))
    if args.houses is not None:
        data = dataclasses.replace(cfg.data, seeds=cfg.data.seeds[: int(args.houses)])
        cfg = dataclasses.replace(cfg, data=data)
    path = train(cfg, cache_dir=args.cache_dir, resume=not args.no_resume)
    print(path)
    return 0


def _shown(path: Path) -> str:
    """``path`` relative to the checkout when it lies inside (no machine paths in reports)."""
    try:
        return Path(path).resolve().relative_to(REPO_ROOT).as_posix()
    except ValueError:
        return str(path)


def _evaluate(args) -> int:
    seeds = split_seeds(args.split)
    if args.houses is not None:
        seeds = seeds[: int(args.houses)]
    det = LearnedDetector(args.weights, threads=args.threads, score_threshold=0.05)
    cache = args.cache_dir or Path(RESULTS_DIR) / "perception" / "cache"
    rep = evaluate(det, seeds, frames_per_house=args.frames_per_house, cache_dir=cache)
    rep["split"], rep["weights"] = args.split, _shown(det.weights)
    rep["weights_sha256"], rep["weights_info"] = file_sha256(det.weights), det.info
    print(format_report(rep))
    if rep["unknown_categories"]:
        print(
            f"categories outside the vocabulary (counted as background): "
            f"{rep['unknown_categories']}"
        )
    if args.out:
        js, md = write_report(rep, args.out)
        print(f"wrote {js} and {md}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``t2nav perception``; returns the exit code. Introduced in notebook 04."""
    args = _parser().parse_args(sys.argv[1:] if argv is None else argv)
    try:
        return _train(args) if args.command == "train" else _evaluate(args)
    except ValueError as exc:
        print(f"t2nav perception: {exc}", file=sys.stderr)
        return 2
