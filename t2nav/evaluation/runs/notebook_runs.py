"""The result lines the results notebooks (06, 07, 08) read: the shipped run, or a small own run.

:func:`notebook_runs` returns the kit's shipped run folder when it holds lines of the current
result schema, and otherwise (or when asked, as notebook 06 does under ``ctx.fast``) runs a
small evaluation of its own on the ``ci`` split with the same code as ``t2nav reproduce``
(:func:`t2nav.evaluation.runs.job.build_job`, :func:`t2nav.evaluation.runs.runner.evaluate`):

- as many episodes from each ``ci`` house (a house-level resample then has every house to draw):
  4 under ``fast`` when the learned detector's weights are shipped, 6 without them, every
  episode otherwise; a 200-step budget under ``fast``, 500 otherwise;
- every configuration asked for under each perception present (learned only when its weights
  are shipped), plus extra ``(perception, config)`` runs (a component-oracle run, say);
- trajectory logs of ``baseline`` and ``full`` (the figures of notebook 08 read them).

Introduced in notebook 06.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs.folders import RUN_CONFIGS, by_perception, load_perceptions
from t2nav.evaluation.runs.job import build_job
from t2nav.evaluation.runs.runner import evaluate
from t2nav.perception.config import LEARNED_WEIGHTS

__all__ = ["NotebookRuns", "notebook_runs", "per_house"]

#: The configurations whose trajectory logs a small run keeps.
LOGGED = ("baseline", "full")


@dataclass(frozen=True)
class NotebookRuns:
    """Which result lines a notebook reads.

    Attributes
    ----------
    runs_by : {perception: {config: list of result-line dicts}}, perceptions in table order
    folder : Path, the run folder the lines are in (``<perception>/<config>.jsonl``)
    split : str, the split of the lines (``"val"`` for the shipped run, ``"ci"`` for an own run)
    shipped : bool, True when the lines are the shipped run's
    note : str, Markdown: which results everything below uses, and why

    Introduced in notebook 06.
    """

    runs_by: dict
    folder: Path
    split: str
    shipped: bool
    note: str

    @property
    def main(self) -> str:
        """The first perception in table order (the learned detector when present)."""
        return next(iter(self.runs_by))


def per_house(episodes: Sequence[Any], n_episodes: int) -> tuple[list[Any], int]:
    """The first ``n_episodes // houses`` episodes of each house, houses in order of appearance.

    Returns
    -------
    (episodes, number of houses)

    Introduced in notebook 06.
    """
    by_house: dict[str, list] = {}
    for e in episodes:
        by_house.setdefault(e.scene_id, []).append(e)
    if not by_house or int(n_episodes) < len(by_house):
        raise ValueError(
            f"n_episodes must be at least the number of houses ({len(by_house)}), "
            f"got {n_episodes!r}"
        )
    k = int(n_episodes) // len(by_house)
    return [e for house in by_house.values() for e in house[:k]], len(by_house)


def _shipped(shipped_dir: Path) -> tuple[dict, str]:
    try:
        found = load_perceptions(shipped_dir)
    except ValueError as exc:  # lines of an older schema, mixed hashes, ...
        return {}, str(exc).split(":")[-1].strip()
    return found, "" if found else "it holds no result file"


def notebook_runs(
    shipped_dir: str | Path,
    work_dir: str | Path,
    *,
    own_run: bool = False,
    fast: bool = True,
    configs: Sequence[str] = RUN_CONFIGS,
    extra: Sequence[tuple[str, str]] = (),
    perceptions: Sequence[str] | None = None,
    n_episodes: int | None = None,
    max_steps: int | None = None,
) -> NotebookRuns:
    """The shipped run when current and ``own_run`` is False, else a small run in ``work_dir``.

    Parameters
    ----------
    shipped_dir : the shipped run folder (``data/results/embedded_val``)
    work_dir : folder for an own run (``<work_dir>/embedded_ci/``; a temporary one in notebooks)
    own_run : run an own evaluation even when the shipped run is current
    fast : the tiny own run (4 or 6 episodes, 200 steps) rather than the whole ``ci`` split
    configs : configurations of an own run, under each perception
    extra : further ``(perception, config)`` runs; those of an absent perception are skipped
    perceptions : of an own run (default: learned and oracle, oracle only without weights)
    n_episodes, max_steps : override the own run's episode count and step budget

    Returns
    -------
    NotebookRuns

    Introduced in notebook 06.
    """
    shipped_dir = Path(shipped_dir)
    shipped, why_not = _shipped(shipped_dir)
    if shipped and not own_run:
        splits = sorted({ln["split"] for r in shipped.values() for v in r.values() for ln in v})
        split = splits[0].split("/")[-1] if len(splits) == 1 else "/".join(splits)
        note = f"Everything below uses the shipped run in `{shipped_dir}`."
        return NotebookRuns(by_perception(shipped), shipped_dir, split, True, note)
    have_weights = (DATA_DIR / LEARNED_WEIGHTS).is_file()
    if perceptions is None:
        perceptions = ("learned", "oracle") if have_weights else ("oracle",)
    split = "ci"
    dataset = datasets.load_dataset("embedded", split)
    if n_episodes is None:
        n_episodes = (4 if have_weights else 6) if fast else len(dataset.episodes)
    budget = int(max_steps) if max_steps is not None else (200 if fast else 500)
    eps, n_houses = per_house(dataset.episodes, n_episodes)
    dis = datasets.distractors_for("embedded", dataset)
    hashes = datasets.data_hashes_for("embedded", dataset)
    run = Path(work_dir) / f"embedded_{split}"
    plan = [(p, c) for p in perceptions for c in configs]
    plan += [(p, c) for p, c in extra if p in perceptions and (p, c) not in plan]
    for perception, cfg in plan:
        logs = run / perception / "logs" / cfg if cfg in LOGGED else None
        job = build_job(
            cfg,
            "embedded",
            split,
            0,
            {"max_steps": budget},
            log_dir=None if logs is None else str(logs),
            perception=perception,
        )
        out = run / perception / f"{cfg}.jsonl"
        evaluate(job, eps, out, workers=1, progress=False, distractors=dis, data_hashes=hashes)
    note = []
    if not shipped:
        note.append(f"**No shipped results of the current schema** in `{shipped_dir}` ({why_not}).")
    no_weights = " (no learned detector weights are shipped, so there is no learned column)"
    note.append(
        f"Everything below uses this notebook's own run: {len(eps)} `{split}` episodes from "
        f"{n_houses} houses, {budget}-step budget, perception {' and '.join(perceptions)}"
        f"{'' if have_weights else no_weights}."
    )
    return NotebookRuns(by_perception(load_perceptions(run)), run, split, False, " ".join(note))
