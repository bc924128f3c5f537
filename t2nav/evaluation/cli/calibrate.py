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

``--approach-grid 0.2,0.3,0.4`` and ``--guess-grid 0.7,0.8,0.9`` sweep
``navigator.approach_score`` and ``navigator.final_guess_frac``, which change the paths: each
pair of the two grids' product runs on its own (:mod:`t2nav.evaluation.calibration.variants`,
a subfolder of the runs folder). The choice is the (approach score, final-guess start, verify
threshold) with the best mean SPL over the configurations; the SR-optimal one is reported
beside it, and every row names the commit of its runs.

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
from t2nav.evaluation.calibration.report import print_tables
from t2nav.evaluation.calibration.sweeps import (
    PAPER_TSLC,
    best_row,
    choose_tslc,
    setting,
    tslc_rows,
    verify_rows,
)
from t2nav.evaluation.calibration.variants import (
    APPROACH_KEY,
    GUESS_KEY,
    SHORT,
    parse_grid,
    variant_dir,
    variants,
)
from t2nav.evaluation.cli.evaluate import add_set_argument
from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs.gitinfo import run_provenance
from t2nav.evaluation.runs.job import build_job, config_value
from t2nav.evaluation.runs.runner import evaluate
from t2nav.perception.components import PERCEPTIONS

#: Configurations calibration may run: those without TSLC (their paths do not depend on it).
CONFIGS = ("baseline", "term")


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
    ap.add_argument(
        "--approach-grid", default=None, help="navigator.approach_score values (runs for each)"
    )
    ap.add_argument(
        "--guess-grid", default=None, help="navigator.final_guess_frac values (runs for each)"
    )
    add_set_argument(ap)
    return ap


def _grids(args, user: dict) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The approach and guess grids; a grid and a ``--set`` of its field exclude each other."""
    out = []
    for key, flag, text in (
        (APPROACH_KEY, "--approach-grid", args.approach_grid),
        (GUESS_KEY, "--guess-grid", args.guess_grid),
    ):
        grid = parse_grid(text, flag, 0.0, 1.0)
        if grid is not None and key in user:
            raise ValueError(f"{flag} and --set {key} both given; use one")
        out.append(grid)
    return out[0], out[1]


def _commits(lines) -> str:
    """The commits that computed ``lines``, comma-separated."""
    return ",".join(sorted({str(ln["git_commit"] or "unknown") for ln in lines}))


def _run_variant(args, configs, overrides, world, eps, dataset, folder, prov) -> dict:
    """The lines of one variant: ``{config: lines}`` (resumed from ``folder``)."""
    by_config = {}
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
            folder / f"{c}.jsonl",
            workers=args.workers,
            distractors=datasets.distractors_for("embedded", dataset),
            data_hashes=datasets.data_hashes_for("embedded", dataset),
            progress=not args.no_progress,
            provenance=prov,
        )
    return by_config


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
    t0 = time.time()
    try:
        approach, guess = _grids(args, user)
        base_job = build_job(
            configs[0], "embedded", args.split, 0, world, overrides, perception=args.perception
        )
        base = {k: float(config_value(base_job.agent_config, k)) for k in SHORT}
        grid = variants(approach or (base[APPROACH_KEY],), guess or (base[GUESS_KEY],))
        dataset = datasets.load_dataset("embedded", args.split, args.episodes_root)
        eps = stratified(dataset.episodes, args.episodes)
        prov = run_provenance([run_dir, out.resolve().parent])
        done = []
        for values in grid:
            folder = variant_dir(run_dir / args.perception, values, base)
            lines = _run_variant(
                args, configs, {**overrides, **values}, world, eps, dataset, folder, prov
            )
            done.append((values, folder, lines))
    except ValueError as exc:
        print(f"t2nav calibrate: {exc}", file=sys.stderr)
        return 2
    wall = time.time() - t0
    all_lines = [ln for _, _, by in done for c in configs for ln in by[c]]
    if any("calibration" not in ln for ln in all_lines):
        print(f"t2nav calibrate: {run_dir} holds lines without calibration data", file=sys.stderr)
        return 2
    vrows, runs_of = [], {}
    for values, folder, by in done:
        runs = [replay_data(by[c][i]) for i in range(len(eps)) for c in configs]
        commit = ",".join(
            sorted({str(ln["git_commit"] or "unknown") for c in configs for ln in by[c]})
        )
        tag = {SHORT[k]: v for k, v in values.items()}
        runs_of[tuple(sorted(tag.items()))] = runs
        for row in verify_rows(runs):
            vrows.append({**tag, **row, "commit": commit, "runs": str(folder)})
    chosen, sr_best = best_row(vrows, configs, "spl"), best_row(vrows, configs, "sr")
    key = tuple(sorted((SHORT[k], chosen[SHORT[k]]) for k in SHORT))
    interval = config_value(base_job.agent_config, "tslc.interval_steps")
    trows = tslc_rows(runs_of[key], chosen["verify_score"], interval, truth="strict")
    lrows = tslc_rows(runs_of[key], chosen["verify_score"], interval, truth="lenient")
    doc = {
        "split": args.split,
        "perception": args.perception,
        "episodes": len(eps),
        "keys": [f"{e.scene_id}/{e.episode_id}" for e in eps],
        "configs": configs,
        "max_steps": base_job.world_config.max_steps,
        "commit": _commits(all_lines),
        "tree_clean": all(ln["tree_clean"] is True for ln in all_lines),
        "runs": str(run_dir),
        "wall_s": round(wall, 1),
        "steps": int(sum(r["steps"] for rs in runs_of.values() for r in rs)),
        "variants": [{SHORT[k]: v for k, v in values.items()} for values, _, _ in done],
        "verify": vrows,
        "chosen": chosen,
        "sr_optimal": sr_best,
        "verify_score": chosen["verify_score"],
        "approach_score": chosen["approach_score"],
        "final_guess_frac": chosen["final_guess_frac"],
        "verify_score_sr": sr_best["verify_score"],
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
    n_runs = sum(len(rs) for rs in runs_of.values())
    print(f"\n{n_runs} runs, {doc['steps']} steps in {wall:.0f} s; wrote {args.out}")
    return 0
