"""``t2nav reproduce``: the kit's main job, five configurations, then tables and figures.

The five: Table II's four ablations and Table II's appendix, full T²-Nav with final guesses
off (``full-noguess``).

Examples::

    t2nav reproduce                    # embedded val, learned perception, 5 configurations
    t2nav reproduce --perception both  # learned, then oracle (perfect detection)
    t2nav reproduce --fast             # the ci split (CI, a few minutes)
    t2nav reproduce --headroom         # + the component oracles (learned; 6 more runs)
    t2nav reproduce --workers 2 --out results/
    t2nav reproduce --dataset hm3d --episodes-root data/datasets/instance_imagenav/hm3d/v3 \\
        --scenes-dir data/scene_datasets [--world mesh] [--profile habitat]

``--dataset hm3d`` runs the ``unigoal`` embodiment profile unless ``--profile`` says otherwise:
T^2-Nav is a plug-in on UniGoal, so the paper's Table I numbers come from UniGoal's settings
(radius 0.10 m, 15 deg turns, 1000 steps, depth to 30 m), not habitat-lab's benchmark's.
``--world mesh`` runs MeshWorld (no habitat-sim) into ``hm3d-mesh_<split>/``: its numbers are
not habitat-sim's.

Writes ``<out>/<dataset>_<split>/``: ``<perception>/<config>.jsonl`` (one line per episode),
``<perception>/logs/`` (trajectories of the baseline and T²-Nav, for the figures),
``<perception>/figures/`` (Figures 6 and 7 as PNG and PDF, one episode as a GIF) and
``tables/`` (Table I, II, stops and loops, module effects: Markdown, LaTeX, JSON; both
perceptions side by side when both were run). Every step resumes: rerunning after an
interruption continues where it stopped.

``--headroom`` runs, under learned perception only, the baseline and full T²-Nav plain and
with each component oracle alone and both together
(:data:`t2nav.evaluation.reporting.headroom.HEADROOM_CONFIGS`; the plain two resume from
``reproduce``'s files) and adds the ``headroom`` table; no figures.

``--perception`` is ``learned`` (default), ``oracle`` or ``both``. Writing into ``data/``
(shipping results) is refused from a dirty git tree, outside git, and onto lines of another
commit, so that every shipped line names the commit that computed it
(:mod:`t2nav.evaluation.runs.gitinfo`).

Introduced in notebook 06.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from t2nav.agent.config import ABLATIONS, APPENDIX
from t2nav.core.paths import DATA_DIR, RESULTS_DIR
from t2nav.evaluation.cli.evaluate import (
    add_run_arguments,
    agent_overrides,
    episodes_of,
    world_choice,
)
from t2nav.evaluation.reporting.animation import episode_gif
from t2nav.evaluation.reporting.figures import comparison_figures, pick_episodes
from t2nav.evaluation.reporting.headroom import HEADROOM_CONFIGS, HEADROOM_PERCEPTION
from t2nav.evaluation.reporting.paper_tables import write_tables
from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs.datasets import episode_key
from t2nav.evaluation.runs.files import read_results
from t2nav.evaluation.runs.gitinfo import RunProvenance, run_provenance
from t2nav.evaluation.runs.job import build_job
from t2nav.evaluation.runs.runner import evaluate
from t2nav.perception.components import PERCEPTIONS
from t2nav.worlds.episodes import scene_basename
from t2nav.worlds.scene import SceneSpec

#: Configurations whose trajectories are logged for the figures.
LOGGED = ("baseline", "full")

#: Run order: Table I's two configurations first, so that an interrupted run already has
#: both Table I rows (and the figures); then the two single-module ablations; then Table II's
#: appendix (``full-noguess``: full T²-Nav with final guesses off).
ORDER = ("baseline", "full", "term", "tslc", *APPENDIX)


def _figures(args, run_dir: Path, dataset, out_dir: Path, perception: str) -> list[Path]:
    """Figures 6 and 7 and one GIF, for the embedded dataset (scene specs are needed)."""
    import matplotlib

    matplotlib.use("Agg")
    scenes_dir = Path(args.scenes_dir) if args.scenes_dir else DATA_DIR / "scenes"

    def spec_of(scene_id):
        return SceneSpec.load(scenes_dir / f"{scene_basename(scene_id)}.json")

    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    fig6, fig7 = comparison_figures(run_dir, dataset, spec_of, n=args.figure_episodes)
    for name, fig in (("fig6_frontiers", fig6), ("fig7_trajectories", fig7)):
        for ext in ("png", "pdf"):
            path = out_dir / f"{name}.{ext}"
            fig.savefig(path, dpi=110)
            written.append(path)
    # the animation: T²-Nav on the first figure episode, rerun with frames recorded
    base = read_results(run_dir / "baseline.jsonl")
    full = read_results(run_dir / "full.jsonl")
    key = pick_episodes(full, base, 1)[0]
    episode = {episode_key(e): e for e in dataset.episodes}[key]
    job = build_job(
        "full",
        args.dataset,
        _split(args),
        args.seed,
        _world_overrides(args),
        agent_overrides(args),
        scenes_dir=args.scenes_dir,
        perception=perception,
    )
    world = job.make_world()
    try:
        agent = job.agent_factory(job.agent_config, job.world_config)
        path = out_dir / f"episode_{key.replace('/', '__')}_full.gif"
        written.append(episode_gif(world, episode, agent, path, seed=args.seed))
    finally:
        world.close()
    return written


def _split(args) -> str:
    return "ci" if args.fast else args.split


def _world_overrides(args):
    return {"max_steps": args.max_steps} if args.max_steps else None


def perceptions_of(choice: str) -> tuple[str, ...]:
    """``("learned",)``, ``("oracle",)`` or, for ``both``, learned then oracle.

    Introduced in notebook 06.
    """
    if choice == "both":
        return ("learned", "oracle")
    if choice not in PERCEPTIONS:
        raise ValueError(f"--perception must be one of {PERCEPTIONS} or both, got {choice!r}")
    return (choice,)


def shipping_provenance(run_dir: Path) -> RunProvenance:
    """The run's provenance; for a ``run_dir`` inside ``data/``, refuse unclean ones.

    Raises
    ------
    ValueError
        Writing into ``data/`` outside git, from a dirty tree (changes under ``run_dir``
        itself do not count), or onto lines computed at another commit.

    Introduced in notebook 06.
    """
    prov = run_provenance([run_dir])
    try:
        Path(run_dir).resolve().relative_to(Path(DATA_DIR).resolve())
    except ValueError:
        return prov  # not shipping: any tree will do, and the lines say which
    if prov.git_commit is None or prov.tree_clean is None:
        raise ValueError(
            f"refusing to write into {run_dir}: not a git checkout, so the "
            "lines could not name their commit"
        )
    if not prov.tree_clean:
        shown = ", ".join(prov.dirty[:5])
        raise ValueError(
            f"refusing to write into {run_dir} from a dirty tree (uncommitted: "
            f"{shown}); commit or stash first, or pass --out results/"
        )
    for path in sorted(Path(run_dir).glob("*/*.jsonl")):
        other = sorted({str(ln["git_commit"]) for ln in read_results(path)} - {prov.git_commit})
        if other:
            raise ValueError(
                f"{path}: lines of commit {other[0]}, not HEAD {prov.git_commit};"
                " shipped lines must come from one commit: delete it to rerun"
            )
    return prov


def main(argv: list[str]) -> int:
    """Entry point of ``t2nav reproduce``; returns the exit code. Introduced in notebook 06."""
    p = argparse.ArgumentParser(prog="t2nav reproduce", description=__doc__.splitlines()[0])
    p.add_argument("--fast", action="store_true", help="the ci split (minutes) instead of val")
    p.add_argument("--split", default="val", help="split when not --fast (default val)")
    p.add_argument("--out", default=str(RESULTS_DIR), help="output root (default results/)")
    p.add_argument(
        "--configs",
        nargs="+",
        default=list(ORDER),
        choices=ABLATIONS + tuple(APPENDIX),
        help="configurations, run in this order (default: %(default)s)",
    )
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--figure-episodes", type=int, default=3)
    p.add_argument("--resamples", type=int, default=10_000, help="bootstrap resamples")
    p.add_argument(
        "--perception",
        choices=(*PERCEPTIONS, "both"),
        default="learned",
        help="learned (default), oracle, or both (learned, then oracle)",
    )
    p.add_argument(
        "--headroom",
        action="store_true",
        help="learned only: baseline and full, plain and with the component oracles",
    )
    add_run_arguments(p)
    args = p.parse_args(argv)
    if args.headroom:
        if args.perception != HEADROOM_PERCEPTION:
            print("t2nav reproduce: --headroom runs learned perception only", file=sys.stderr)
            return 2
        args.configs, args.no_figures = list(HEADROOM_CONFIGS), True
    split = _split(args)
    t_start = time.perf_counter()
    try:
        world, profile = world_choice(args)
        run_dir = Path(args.out) / f"{datasets.dataset_label(args.dataset, world)}_{split}"
        perceptions = perceptions_of(args.perception)
        flat = sorted(p.name for p in run_dir.glob("*.jsonl"))
        if flat:
            raise ValueError(
                f"{run_dir} holds result files of the older flat layout ({flat[0]}"
                ", ...); move or delete them: runs now go to <perception>/"
            )
        prov = shipping_provenance(run_dir)
        dataset = datasets.load_dataset(
            args.dataset, split, args.episodes_root, args.scenes_dir, world
        )
        eps = episodes_of(args, dataset)
        distractors = datasets.distractors_for(args.dataset, dataset, args.scenes_dir)
        hashes = datasets.data_hashes_for(args.dataset, dataset, args.scenes_dir)
        for perception in perceptions:
            p_dir = run_dir / perception
            for cfg in args.configs:
                job = build_job(
                    cfg,
                    args.dataset,
                    split,
                    args.seed,
                    _world_overrides(args),
                    agent_overrides(args),
                    episodes_root=args.episodes_root,
                    scenes_dir=args.scenes_dir,
                    log_dir=str(p_dir / "logs" / cfg) if cfg in LOGGED else None,
                    world=world,
                    profile=profile,
                    perception=perception,
                )
                t0 = time.perf_counter()
                lines = evaluate(
                    job,
                    eps,
                    p_dir / f"{cfg}.jsonl",
                    workers=args.workers,
                    backend=args.backend,
                    client=args.scheduler,
                    distractors=distractors,
                    data_hashes=hashes,
                    progress=not args.no_progress,
                    provenance=prov,
                )
                sr = 100.0 * sum(ln["success_1m"] for ln in lines) / max(len(lines), 1)
                print(
                    f"[{perception} {cfg}] {len(lines)} episodes, SR@1.0m {sr:.1f} "
                    f"({time.perf_counter() - t0:.0f} s)",
                    flush=True,
                )
        command = ["t2nav", "reproduce", *argv]
        tables = run_dir / "tables"
        paths = write_tables(run_dir, tables, args.dataset, args.resamples, 0, None, command, prov)
    except ValueError as exc:
        print(f"t2nav reproduce: {exc}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    if not args.no_figures:
        if args.dataset != "embedded":
            print("figures: skipped (top-down maps need the embedded scene specs)")
        elif not set(LOGGED) <= set(args.configs):
            print("figures: skipped (need the baseline and full configurations)")
        else:
            for perception in perceptions:
                p_dir = run_dir / perception
                for path in _figures(args, p_dir, dataset, p_dir / "figures", perception):
                    print(path)
    print(f"done in {time.perf_counter() - t_start:.0f} s -> {run_dir}")
    return 0
