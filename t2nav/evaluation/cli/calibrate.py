"""``t2nav calibrate``: set the agent's verify threshold and TSLC's settings on the train split.

One run per perception (``--perception oracle | learned``) on a stratified subset of a split
(``train`` by default; ``val`` is refused). Each episode runs once per configuration without
TSLC (``baseline``, ``term``) at ``verify_score = inf``: every candidate reached is checked
and rejected until the final guess. The runs go through the evaluation's runner
(:func:`t2nav.evaluation.runs.runner.evaluate`) into ``--runs``
(``<runs>/<perception>/<config>.jsonl``, default ``<out>.runs/``, each with its resolved
``<config>.config.yaml``): rerunning resumes and a finished folder is re-analysed without
running anything. The sweeps replay those runs exactly
(:mod:`t2nav.evaluation.calibration.sweeps`); ``--out`` gets their tables as JSON.

Introduced in notebook 06.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

from t2nav.core.overrides import parse_assignments
from t2nav.evaluation.calibration.episodes import calibration_line, replay_data, stratified
from t2nav.evaluation.calibration.sweeps import (
    PAPER_TSLC,
    choose_tslc,
    choose_verify,
    setting,
    tslc_rows,
    verify_rows,
)
from t2nav.evaluation.cli.evaluate import add_set_argument
from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs.gitinfo import run_provenance
from t2nav.evaluation.runs.job import build_job, config_value
from t2nav.evaluation.runs.runner import evaluate
from t2nav.perception.components import PERCEPTIONS

#: Configurations calibration may run: those without TSLC (their paths do not depend on it).
CONFIGS = ("baseline", "term")


def _fmt(v) -> str:
    return "  -  " if v is None else f"{v:5.3f}"


def print_tables(doc: dict) -> None:
    """Print the verify and TSLC tables of a calibration ``doc`` (the JSON written).

    Introduced in notebook 06.
    """
    cfgs = doc["configs"]
    print(f"verify_score on {doc['split']} ({doc['perception']}, {doc['episodes']} episodes)")
    print("tau    " + "".join(f"{c + ' SR':>13}" for c in cfgs) + "   P     R     F1   fg/none")
    for r in doc["verify"]:
        a = r["all"]
        kinds = f"{a.get('final_guess', 0)}/{a.get('none', 0)}"
        srs = "".join(f"{r[c]['sr']:13.3f}" for c in cfgs)
        prf = f"{_fmt(a['precision'])} {_fmt(a['recall'])} {_fmt(a['f1'])}"
        print(f"{r['verify_score']:.3f}{srs}  {prf}  {kinds}")
    print(f"chosen verify_score = {doc['verify_score']} (the old stop_score was 0.55)\n")
    print(f"TSLC against the {doc.get('tslc_truth', 'lenient')} truth")
    print("TSLC (theta_w, min_features, exclude_recent): P R F1 detections episodes_fired")
    best = doc["tslc_chosen"]
    for r in doc["tslc"]:
        mark = " <- chosen" if r is best or setting(r) == setting(best) else ""
        mark += " <- paper" if setting(r) == PAPER_TSLC else ""
        if r["min_features"] in (0, 1, 2) or mark:
            prf = f"{_fmt(r['precision'])} {_fmt(r['recall'])} {_fmt(r['f1'])}"
            print(f"{setting(r)!s:<16} {prf} {r['detections']:5d} {r['episodes_fired']:.2f}{mark}")


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="t2nav calibrate", description=__doc__.split("\n\n")[0])
    ap.add_argument("--split", default="train")
    ap.add_argument("--perception", choices=PERCEPTIONS, default="oracle")
    ap.add_argument("--episodes", type=int, default=48, help="stratified subset size")
    ap.add_argument("--configs", default=",".join(CONFIGS))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-steps", type=int, default=None, help="override the world's budget")
    ap.add_argument("--weights", default=None, help="learned detector weights (default shipped)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads of the detector")
    ap.add_argument("--episodes-root", default=None)
    ap.add_argument("--out", required=True, help="JSON file to write")
    ap.add_argument(
        "--runs",
        default=None,
        help="folder of the runs' result files (default <out>.runs/): resumed when it exists",
    )
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_set_argument(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    """``t2nav calibrate``. Introduced in notebook 06."""
    args = _parser().parse_args(argv)
    if args.split == "val":
        raise SystemExit("t2nav calibrate: never tune on val; use train (or ci)")
    configs = args.configs.split(",")
    if any(c not in CONFIGS for c in configs):
        raise SystemExit("t2nav calibrate: --configs must be baseline and/or term (no TSLC)")
    user = parse_assignments(args.overrides)
    if "navigator.verify_score" in user:
        raise SystemExit("t2nav calibrate: navigator.verify_score is what it sets (runs at inf)")
    overrides = {
        **user,
        "navigator.verify_score": float("inf"),
        "detector.weights": args.weights,
        "detector.threads": int(args.threads),
    }
    world = {} if args.max_steps is None else {"max_steps": args.max_steps}
    out = Path(args.out)
    run_dir = Path(args.runs) if args.runs else out.with_name(out.stem + ".runs")
    dataset = datasets.load_dataset("embedded", args.split, args.episodes_root)
    eps = stratified(dataset.episodes, args.episodes)
    keys = [f"{e.scene_id}/{e.episode_id}" for e in eps]
    prov = run_provenance([run_dir, out.resolve().parent])
    t0 = time.time()
    by_config = {}
    try:
        for c in configs:
            job = build_job(
                c,
                "embedded",
                args.split,
                0,
                world,
                overrides,
                episodes_root=args.episodes_root,
                perception=args.perception,
            )
            by_config[c] = evaluate(
                replace(job, line_fn=calibration_line),
                eps,
                run_dir / args.perception / f"{c}.jsonl",
                workers=args.workers,
                distractors=datasets.distractors_for("embedded", dataset),
                data_hashes=datasets.data_hashes_for("embedded", dataset),
                progress=not args.no_progress,
                provenance=prov,
            )
    except ValueError as exc:
        print(f"t2nav calibrate: {exc}", file=sys.stderr)
        return 2
    wall = time.time() - t0
    lines = [ln for c in configs for ln in by_config[c]]
    if any("calibration" not in ln for ln in lines):
        print(f"t2nav calibrate: {run_dir} holds lines without calibration data", file=sys.stderr)
        return 2
    runs = [replay_data(by_config[c][i]) for i in range(len(eps)) for c in configs]
    vrows = verify_rows(runs)
    tau = choose_verify(vrows, configs)
    interval = config_value(job.agent_config, "tslc.interval_steps")
    trows = tslc_rows(runs, tau, interval, truth="strict")
    lrows = tslc_rows(runs, tau, interval, truth="lenient")
    commits = sorted({str(ln["git_commit"] or "unknown") for ln in lines})
    doc = {
        "split": args.split,
        "perception": args.perception,
        "episodes": len(eps),
        "keys": keys,
        "configs": configs,
        "max_steps": job.world_config.max_steps,
        "commit": ",".join(commits),
        "tree_clean": all(ln["tree_clean"] is True for ln in lines),
        "runs": str(run_dir),
        "wall_s": round(wall, 1),
        "steps": int(sum(r["steps"] for r in runs)),
        "verify": vrows,
        "verify_score": tau,
        "tslc_truth": "strict (exploring-mode revisits, matched place within 1.0 m)",
        "tslc": trows,
        "tslc_chosen": choose_tslc(trows),
        "tslc_paper": next(r for r in trows if setting(r) == PAPER_TSLC),
        "tslc_lenient": lrows,
        "tslc_chosen_lenient": choose_tslc(lrows),
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1))
    print_tables(doc)
    lc = doc["tslc_chosen_lenient"]
    print(f"lenient truth (any revisit in the window) chooses {setting(lc)}: F1 {_fmt(lc['f1'])}")
    print(f"\n{len(runs)} runs, {doc['steps']} steps in {wall:.0f} s; wrote {args.out}")
    return 0
