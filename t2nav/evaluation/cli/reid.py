"""``t2nav reid``: the re-identification pair set and its measurement on a split.

``t2nav reid measure --split train --out data/reid/train_pairs.json`` builds the pairs of
the split's episodes as they are (:mod:`t2nav.evaluation.reid.pairs`), scores every
candidate (:mod:`t2nav.evaluation.reid.measure`) and writes the per-pair rows and the report
(JSON), with the report's Markdown table beside it (``.md``); ``t2nav reid report <file>``
summarises a written file again; ``t2nav reid cv --pairs data/reid/train_pairs.json --folds 5
--out data/reid/blend_cv.json`` cross-validates the blend's weight and ramp by house and adopts
one (:mod:`t2nav.evaluation.reid.cv`), with a Markdown page beside it. Never run on
``val``: the choice of a score is made on train.

Introduced in notebook 04.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

from t2nav.evaluation.reid.config import ReidPairsConfig
from t2nav.evaluation.reid.cv import cross_validate
from t2nav.evaluation.reid.cv_report import cv_markdown
from t2nav.evaluation.reid.measure import score_pairs
from t2nav.evaluation.reid.pairs import build_pairs
from t2nav.evaluation.reid.report import markdown, summarise
from t2nav.evaluation.reid.sweep import DENSE_GRID, pairs_from_rows, sweep_dense
from t2nav.evaluation.runs.gitinfo import run_provenance
from t2nav.perception.config import DetectorConfig, EncoderConfig
from t2nav.perception.detectors import make_detector
from t2nav.perception.encoders import make_encoder
from t2nav.worlds.episodes import load_split
from t2nav.worlds.minihouse import MiniHouseWorld

__all__ = ["main"]

_ITEM = r'(?:[-+.\w]+|"[^"\s]*")'
_FLAT_LIST = re.compile(rf"\[\s+({_ITEM}(?:,\s+{_ITEM})*)\s+\]")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="t2nav reid", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("measure", help="build the pairs of a split and score every candidate")
    m.add_argument("--split", default="train", help="episode split (train or ci; never val)")
    m.add_argument("--out", type=Path, required=True, help="report JSON (a .md goes beside it)")
    m.add_argument("--max-pairs", type=int, default=None, help="pairs per kind (default 240)")
    m.add_argument("--detector", default="learned", help="perception of the baseline")
    m.add_argument("--episodes-root", default=None, help="folder of split folders")
    r = sub.add_parser("report", help="summarise a measure file's pairs again (no rendering)")
    r.add_argument("path", type=Path, help="a 't2nav reid measure' JSON, rewritten in place")
    d = sub.add_parser("sweep-dense", help="the dense matcher's settings swept on a measure file")
    d.add_argument("path", type=Path, help="a 't2nav reid measure' JSON (its pairs)")
    d.add_argument("--out", type=Path, required=True, help="sweep JSON")
    c = sub.add_parser("cv", help="house-grouped cross-validation of the blend; adopts a value")
    c.add_argument("--pairs", type=Path, required=True, help="a 't2nav reid measure' JSON")
    c.add_argument("--folds", type=int, default=5, help="folds over the houses (default 5)")
    c.add_argument("--candidate", default="dense", help="the blended score (default dense)")
    c.add_argument("--out", type=Path, required=True, help="CV JSON (a .md goes beside it)")
    return p


def _measure(args) -> int:
    if args.split == "val":
        print("t2nav reid: refusing split 'val' (choices are made on train)", file=sys.stderr)
        return 2
    prov = run_provenance(exclude=[args.out.parent])  # the code this run starts from
    cfg = ReidPairsConfig()
    if args.max_pairs is not None:
        cfg = replace(cfg, max_pairs_per_kind=int(args.max_pairs))
    encoder = make_encoder(EncoderConfig())
    detector = make_detector(DetectorConfig(args.detector))
    dataset = load_split(args.episodes_root, args.split)
    world = MiniHouseWorld(render_ids=True)
    t0 = time.time()
    log = lambda msg: print(f"[{time.time() - t0:7.1f} s] {msg}", flush=True)  # noqa: E731
    pairs = build_pairs(dataset, world, cfg)
    log(f"{len(pairs)} pairs built")
    rows = score_pairs(dataset, world, pairs, detector, encoder, cfg, log)
    world.close()
    meta = {
        "split": args.split,
        "detector": args.detector,
        "config": asdict(cfg),
        "commit": prov.git_commit,
        "tree_clean": prov.tree_clean,
        "episodes_root": args.episodes_root,
        "command": "t2nav reid " + " ".join(sys.argv[2:] if len(sys.argv) > 2 else []),
    }
    report = summarise(rows, meta)
    _write(args.out, report, rows)
    log(f"wrote {args.out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """``t2nav reid measure ...``. Introduced in notebook 04."""
    args = _parser().parse_args(argv)
    if args.command == "measure":
        return _measure(args)
    if args.command == "cv":
        return _cv(args)
    doc = json.loads(args.path.read_text())
    if args.command == "sweep-dense":
        return _sweep(args, doc)
    report = summarise(doc["pairs"], doc["report"].get("meta"))
    _write(args.path, report, doc["pairs"])
    return 0


def _sweep(args, doc: dict) -> int:
    split = doc["report"]["meta"].get("split", "train")
    if split == "val":
        print("t2nav reid: refusing a val measure file", file=sys.stderr)
        return 2
    dataset = load_split(doc["report"]["meta"].get("episodes_root"), split)
    world = MiniHouseWorld(render_ids=True)
    t0 = time.time()
    log = lambda msg: print(f"[{time.time() - t0:7.1f} s] {msg}", flush=True)  # noqa: E731
    rows = sweep_dense(dataset, world, pairs_from_rows(doc["pairs"]), log=log)
    world.close()
    meta = {"split": split, "from": str(args.path), "commit": run_provenance().git_commit}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"meta": meta, "grid": DENSE_GRID, "rows": rows}, indent=1))
    for r in rows[:10]:
        print(r)
    return 0


def _cv(args) -> int:
    doc = json.loads(args.pairs.read_text())
    pmeta = doc["report"].get("meta", {})
    if pmeta.get("split") != "train":
        print(f"t2nav reid cv: {args.pairs} is split {pmeta.get('split')!r}, not train",
              file=sys.stderr)  # fmt: skip
        return 2
    prov = run_provenance(exclude=[args.out.parent])
    cv = cross_validate(doc["pairs"], args.candidate, args.folds)
    meta = {
        "split": "train",
        "pairs": args.pairs.as_posix(),
        "pairs_commit": pmeta.get("commit"),
        "commit": prov.git_commit,
        "tree_clean": prov.tree_clean,
        "command": f"t2nav reid cv --pairs {args.pairs.as_posix()} --folds {args.folds} "
        f"--candidate {args.candidate} --out {args.out.as_posix()}",
    }
    out = {"meta": meta, "cv": cv}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"meta": meta, "cv": {**cv, "grid": "GRID"}}, indent=1)
    text = re.sub(_FLAT_LIST, lambda m: f"[{' '.join(m[1].split())}]", text)  # one line each
    grid = ",\n".join(f"   {json.dumps(c)}" for c in cv["grid"])  # a candidate a line
    args.out.write_text(text.replace('"grid": "GRID"', f'"grid": [\n{grid}\n  ]') + "\n")
    args.out.with_suffix(".md").write_text(cv_markdown(out))
    print(cv_markdown(out))
    return 0


def _write(path: Path, report: dict, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    pairs = ",\n".join(json.dumps(r, separators=(",", ":")) for r in rows)  # a pair a line
    head = json.dumps({"report": report}, indent=1)[:-2]
    path.write_text(f'{head},\n "pairs": [\n{pairs}\n]}}\n')
    path.with_suffix(".md").write_text(markdown(report))
    print(markdown(report))
