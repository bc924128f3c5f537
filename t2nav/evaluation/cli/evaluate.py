"""``t2nav evaluate``: run one configuration on a split, resumably, in parallel.

Example::

    t2nav evaluate --split val --config full --workers 2 --perception learned
    t2nav evaluate --split ci --config baseline --out results/ci_baseline.jsonl --limit 4
    t2nav evaluate --dataset hm3d --world mesh --split val --config full \\
        --episodes-root data/datasets/instance_imagenav/hm3d/v3 --scenes-dir data/scene_datasets

``--perception oracle|learned`` (default: AgentConfig's) picks the detector; the default
result file is ``results/<dataset>_<split>/<perception>/<config>.jsonl``. Rerunning the same
command skips finished episodes; a killed run loses only the episodes in flight.
``--backend dask --scheduler tcp://host:8786`` runs on an existing Dask cluster.
``--set key.path=value`` (repeatable) overrides a field of the agent configuration; the
resolved configuration is written beside the result file as ``<config>.config.yaml``.

Introduced in notebook 06.
"""

from __future__ import annotations

import argparse
import sys

from t2nav.agent.config import parse_config_name
from t2nav.core.overrides import parse_assignments
from t2nav.core.paths import RESULTS_DIR
from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs.job import build_job
from t2nav.evaluation.runs.runner import evaluate
from t2nav.perception.components import PERCEPTIONS


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    """Options shared by ``evaluate`` and ``reproduce``. Introduced in notebook 06."""
    p.add_argument("--dataset", choices=("embedded", "hm3d"), default="embedded")
    p.add_argument(
        "--world",
        choices=datasets.WORLDS,
        default=None,
        help="hm3d only: habitat (habitat-sim, navmesh; default) or mesh (MeshWorld, "
        "occupancy from the mesh; its numbers are not habitat-sim's)",
    )
    p.add_argument(
        "--profile",
        choices=("unigoal", "habitat", "embedded"),
        default=None,
        help=f"hm3d only: embodiment profile (default {datasets.HM3D_PROFILE}, the "
        "paper's baseline; habitat = habitat-lab's benchmark)",
    )
    p.add_argument(
        "--episodes-root",
        default=None,
        help="folder holding <split>/<split>.json.gz (default: the shipped splits)",
    )
    p.add_argument(
        "--scenes-dir",
        default=None,
        help="scene specs (embedded, default data/scenes) or HM3D scene_datasets",
    )
    p.add_argument("--workers", type=int, default=1, help="local worker processes")
    p.add_argument("--backend", choices=("local", "dask"), default="local")
    p.add_argument(
        "--scheduler",
        default=None,
        help="Dask scheduler address (default: an in-process LocalCluster)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--limit", type=int, default=None, help="only the first N episodes")
    p.add_argument("--max-steps", type=int, default=None, help="override WorldConfig.max_steps")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_set_argument(p)


def add_set_argument(p: argparse.ArgumentParser) -> None:
    """``--set key.path=value`` (repeatable): dotted overrides of the agent configuration.

    Introduced in notebook 06.
    """
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a field of the agent configuration, e.g. --set navigator.verify_score=0.7 "
        "(repeatable; parsed by the field's type; the run folder's <config>.config.yaml "
        "holds the resolved result)",
    )


def agent_overrides(args) -> dict[str, str]:
    """``{dotted key: value text}`` of the ``--set`` options. Introduced in notebook 06."""
    return parse_assignments(args.overrides)


def world_choice(args) -> tuple[str, str]:
    """``(world, profile)`` of the command line; ValueError for them without ``--dataset hm3d``.

    Introduced in notebook 06.
    """
    if args.dataset != "hm3d" and (args.world or args.profile):
        raise ValueError(
            "--world and --profile apply to --dataset hm3d (the embedded dataset "
            "runs MiniHouseWorld with the embedded profile)"
        )
    return args.world or "habitat", args.profile or datasets.HM3D_PROFILE


def episodes_of(args, dataset):
    """The split's episodes, cut to ``--limit``. Introduced in notebook 06."""
    eps = list(dataset.episodes)
    if args.limit is not None:
        if args.limit < 1:
            raise ValueError(f"--limit must be >= 1, got {args.limit}")
        eps = eps[: args.limit]
    return eps


def _config_arg(text: str) -> str:
    try:
        parse_config_name(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc
    return text


def main(argv: list[str]) -> int:
    """Entry point of ``t2nav evaluate``; returns the exit code. Introduced in notebook 06."""
    p = argparse.ArgumentParser(prog="t2nav evaluate", description=__doc__.splitlines()[0])
    p.add_argument("--split", required=True, help="split name, e.g. ci or val")
    p.add_argument(
        "--config",
        required=True,
        type=_config_arg,
        help="baseline, term, tslc, full or full-noguess, optionally +rec_oracle / +loops_oracle",
    )
    p.add_argument(
        "--out",
        default=None,
        help="result file (default results/<dataset>_<split>/<perception>/<config>.jsonl)",
    )
    p.add_argument(
        "--perception",
        choices=PERCEPTIONS,
        default=None,
        help="oracle (exact masks and labels) or learned (the kit's detector); "
        "default: AgentConfig's",
    )
    p.add_argument("--log-dir", default=None, help="also write per-episode trajectory logs")
    add_run_arguments(p)
    args = p.parse_args(argv)
    try:
        world, profile = world_choice(args)
        job = build_job(
            args.config,
            args.dataset,
            args.split,
            args.seed,
            world_overrides={"max_steps": args.max_steps} if args.max_steps else None,
            agent_overrides=agent_overrides(args),
            episodes_root=args.episodes_root,
            scenes_dir=args.scenes_dir,
            log_dir=args.log_dir,
            world=world,
            profile=profile,
            perception=args.perception,
        )
        dataset = datasets.load_dataset(
            args.dataset, args.split, args.episodes_root, args.scenes_dir, world
        )
        eps = episodes_of(args, dataset)
        label = datasets.dataset_label(args.dataset, world)
        out = args.out or datasets.default_out(
            RESULTS_DIR, label, args.split, args.config, job.perception
        )
        lines = evaluate(
            job,
            eps,
            out,
            workers=args.workers,
            backend=args.backend,
            client=args.scheduler,
            distractors=datasets.distractors_for(args.dataset, dataset, args.scenes_dir),
            data_hashes=datasets.data_hashes_for(args.dataset, dataset, args.scenes_dir),
            progress=not args.no_progress,
        )
    except ValueError as exc:
        print(f"t2nav evaluate: {exc}", file=sys.stderr)
        return 2
    n = len(lines)
    sr = 100.0 * sum(ln["success_1m"] for ln in lines) / max(n, 1)
    spl = 100.0 * sum(ln["spl_1m"] for ln in lines) / max(n, 1)
    print(f"{args.config}: {n} episodes, SR@1.0m {sr:.1f}, SPL@1.0m {spl:.1f} -> {out}")
    return 0
