"""Provenance of a study root: its ``spec/`` and ``headline/`` result files trace to committed
code and rerun line for line.

A study root (``t2nav study val --out ROOT``, :mod:`t2nav.evaluation.study.val`) holds two
sub-roots, ``spec/`` and ``headline/``, each a study of ``<perception>/<explorer>/<name>.jsonl``
files with their resolved YAML (:func:`t2nav.evaluation.runs.study.load_study`).
``t2nav provenance check --study ROOT`` (:func:`t2nav.evaluation.cli.provenance.check_study_root`)
runs the three checks of a run folder on every such file:

a. **Commits** of every line (:func:`check_study_commits`).
b. **Reruns** (:func:`rerun_plan`, :func:`check_study_reruns`): a stratified sample of each
   file reruns line for line through :func:`~t2nav.evaluation.runs.provenance.check_reruns`,
   its job rebuilt from the file's YAML by
   :func:`~t2nav.evaluation.runs.provenance.job_of_lines` (a file's name is not a
   configuration: the lines name theirs, ``baseline``, ``term``, ``tslc`` or ``full``).
c. **Tables**: each sub-root's ``tables/`` regenerates byte for byte
   (:func:`t2nav.evaluation.reporting.study_tables.check_study_tables`, wired in the command
   line, which may import the reporting layer; :func:`tables_dirs` lists them).

**The sample.** The shipped run folder's check reruns at least 8 episodes per configuration
(baseline, term, tslc, full, ...) and perception, i.e. per file. A study root has about 41
files, most of them readings of the same few configurations, so here a *configuration kind* is
the module a file runs under one perception (:attr:`~t2nav.evaluation.runs.study.StudyFile.module`:
baseline, TeRM, TSLC, both, read from its YAML) over the whole root, sub-roots and explorers
together. Each file reruns ``per_file`` episodes, and more where its kind has few files, so
that every kind and perception reruns at least ``per_kind`` (:func:`sample_sizes`). Within a
file the episodes are drawn one per stratum first (TSLC fired; the outcome changed against the
baseline of the same sub-root, explorer and perception; each stop kind; look-alike; success;
failure: :func:`t2nav.evaluation.runs.provenance.strata`), then at random, seeded by the file's
path (:func:`file_sample`).

Introduced in notebook 06.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from t2nav.evaluation.runs.lines import line_key
from t2nav.evaluation.runs.provenance import (
    Rerunner,
    SplitEpisodes,
    check_commits,
    check_reruns,
    job_of_lines,
    strata,
)
from t2nav.evaluation.runs.resolved import config_path, read_resolved
from t2nav.evaluation.runs.study import StudyFile, load_study

__all__ = [
    "PER_KIND",
    "SUB_ROOTS",
    "check_study_commits",
    "check_study_reruns",
    "file_sample",
    "is_study_root",
    "load_study_root",
    "rerun_plan",
    "result_files",
    "sample_sizes",
    "study_rerunner",
    "tables_dirs",
]

#: The sub-roots of a study root (``t2nav study val`` writes both).
SUB_ROOTS = ("spec", "headline")

#: Episodes rerun at least per configuration kind and perception (the shipped run folder's 8).
PER_KIND = 8

#: The paper configuration each module's file stands for in :func:`strata`.
ROLE = {
    "baseline": "baseline",
    "TeRM": "term",
    "TSLC": "tslc",
    "both": "full",
    "kit rule": "kit_rule",
}


def is_study_root(path: str | Path) -> bool:
    """Whether ``path`` has a ``spec/`` or ``headline/`` sub-root. Introduced in notebook 06."""
    return any((Path(path) / sub).is_dir() for sub in SUB_ROOTS)


def result_files(root: str | Path) -> list[Path]:
    """Every ``.jsonl`` under ``root`` but a ``tables`` folder's. Introduced in notebook 06."""
    root = Path(root)
    return [
        p for p in sorted(root.rglob("*.jsonl")) if "tables" not in p.relative_to(root).parts[:-1]
    ]


def load_study_root(root: str | Path) -> dict[str, list[StudyFile]]:
    """``{sub-root name: its files}`` of a study root, every result file under it read.

    Raises
    ------
    ValueError
        ``root`` has neither sub-root, a result file lies outside
        ``<sub-root>/<perception>/<explorer>/<name>.jsonl`` (it would go unchecked; files in a
        ``tables`` folder are the tables'), or a sub-root fails
        :func:`~t2nav.evaluation.runs.study.load_study` (no file, a file without its YAML,
        lines that disagree with it).

    Introduced in notebook 06.
    """
    root = Path(root)
    if not is_study_root(root):
        raise ValueError(f"study root {str(root)!r}: has no {' or '.join(SUB_ROOTS)} folder")
    out = {sub: load_study(root / sub) for sub in SUB_ROOTS if (root / sub).is_dir()}
    read = {f.path.resolve() for files in out.values() for f in files}
    stray = [str(p) for p in result_files(root) if p.resolve() not in read]
    if stray:
        raise ValueError(
            f"study root {str(root)!r}: result files outside <sub-root>/<perception>/"
            f"<registered explorer>/<name>.jsonl, which no check would read: {', '.join(stray)}"
        )
    return out


def _label(root: Path, f: StudyFile) -> str:
    return f.path.parent.relative_to(root).as_posix()


def _runs(root: Path, study: dict[str, list[StudyFile]]) -> dict[str, dict[str, list]]:
    runs: dict[str, dict[str, list]] = {}
    for f in (f for files in study.values() for f in files):
        runs.setdefault(_label(root, f), {})[f.name] = f.lines
    return runs


def check_study_commits(root: str | Path, study: dict[str, list[StudyFile]]) -> list[str]:
    """Problems with the recorded commits of every line of a study root (each names the file
    by its path under ``root`` and the episode). Introduced in notebook 06."""
    return check_commits(_runs(Path(root), study))


def sample_sizes(files: Sequence, per_file: int, per_kind: int = PER_KIND) -> list[int]:
    """Episodes to rerun of each of ``files`` (with ``module``, ``perception``, ``lines``):
    ``max(per_file, ceil(per_kind / k))``, ``k`` the files of its module and perception, and
    all of a file's lines when it has fewer.

    Raises
    ------
    ValueError
        ``per_file`` below 1 or ``per_kind`` below 0.

    Introduced in notebook 06.
    """
    if per_file < 1 or per_kind < 0:
        raise ValueError(f"per_file must be >= 1 and per_kind >= 0, got {per_file}, {per_kind}")
    count: dict[tuple[str, str], int] = {}
    for f in files:
        count[(f.module, f.perception)] = count.get((f.module, f.perception), 0) + 1
    return [
        min(len(f.lines), max(per_file, math.ceil(per_kind / count[(f.module, f.perception)])))
        for f in files
    ]


def file_sample(
    f: StudyFile, n: int, baseline: StudyFile | None = None, seed: int = 0, tag: str = ""
) -> list[str]:
    """``n`` episode keys of ``f``, in file order: one of each stratum not yet drawn, in
    :func:`~t2nav.evaluation.runs.provenance.strata`'s order (outcome changes against
    ``baseline``), then seeded random ones; ``tag`` (the file's path under its root) seeds it.

    Introduced in notebook 06.
    """
    role = ROLE[f.module]
    p_runs = {role: f.lines}
    if baseline is not None and baseline is not f:
        p_runs["baseline"] = baseline.lines
    rng = np.random.default_rng([int(seed), zlib.crc32(tag.encode("utf-8"))])
    order = [line_key(ln) for ln in f.lines]
    chosen: set[str] = set()
    for _, keys, _ in strata(p_runs, role):
        if len(chosen) >= n:
            break
        if keys and not keys & chosen:
            chosen.add(str(rng.choice(sorted(keys))))
    rest = sorted(set(order) - chosen)
    extra = min(n, len(order)) - len(chosen)
    if extra > 0:
        chosen |= set(rng.choice(rest, size=extra, replace=False).tolist())
    return [k for k in order if k in chosen]


def _baseline(files: Sequence[StudyFile], f: StudyFile) -> StudyFile | None:
    found = [
        g
        for g in files
        if (g.explorer, g.perception, g.module) == (f.explorer, f.perception, "baseline")
    ]
    return found[0] if len(found) == 1 else None


def rerun_plan(
    root: str | Path,
    study: dict[str, list[StudyFile]],
    per_file: int,
    per_kind: int = PER_KIND,
    seed: int = 0,
) -> dict[str, dict[str, list]]:
    """``{folder under root: {file name: lines to rerun}}``: each file's :func:`file_sample`
    of :func:`sample_sizes` episodes. Introduced in notebook 06."""
    root = Path(root)
    pairs = [(f, sub) for sub in study.values() for f in sub]
    sizes = sample_sizes([f for f, _ in pairs], per_file, per_kind)
    plan: dict[str, dict[str, list]] = {}
    for (f, sub), n in zip(pairs, sizes):
        label = _label(root, f)
        keys = set(file_sample(f, n, _baseline(sub, f), seed, f"{label}/{f.name}.jsonl"))
        plan.setdefault(label, {})[f.name] = [ln for ln in f.lines if line_key(ln) in keys]
    return plan


def study_rerunner(
    root: str | Path,
    study: dict[str, list[StudyFile]],
    scenes_dir: str | None = None,
    episodes_root: str | None = None,
) -> Rerunner:
    """A rerunner of a study root's files: ``(folder under root, file name, lines, workers)``.

    The job is the one that made the file, rebuilt by
    :func:`~t2nav.evaluation.runs.provenance.job_of_lines` from its lines (configuration,
    split, seed, recorded backends) and its resolved YAML (every agent and world value, a
    field added since at its earlier behaviour); the episodes are the lines' own of the
    embedded split (read once per split), rerun now.

    Introduced in notebook 06.
    """
    root = Path(root)
    by_label = {(_label(root, f), f.name): f for sub in study.values() for f in sub}
    splits = SplitEpisodes(episodes_root, scenes_dir)

    def rerun(label: str, name: str, lines: list, workers: int) -> list:
        f = by_label[(label, name)]
        split = splits.of(lines)[0]
        doc = read_resolved(config_path(f.path))
        config = str(lines[0]["config"])
        job = job_of_lines(lines, config, f.perception, split, episodes_root, scenes_dir, doc)
        return splits.rerun(job, lines, workers)

    return rerun


def check_study_reruns(
    root: str | Path,
    study: dict[str, list[StudyFile]],
    per_file: int,
    per_kind: int = PER_KIND,
    seed: int = 0,
    workers: int = 1,
    rerunner: Rerunner | None = None,
) -> list[str]:
    """Rerun the :func:`rerun_plan` of a study root; problems, each naming the file.

    Every planned line is rerun: :func:`~t2nav.evaluation.runs.provenance.check_reruns`
    samples at least ``per_config`` lines of a file, all of them when it has no more, so it is
    given the plan's lines with ``per_config`` their largest count.

    Introduced in notebook 06.
    """
    plan = rerun_plan(root, study, per_file, per_kind, seed)
    largest = max(len(lines) for by_name in plan.values() for lines in by_name.values())
    rerunner = rerunner or study_rerunner(root, study)
    return check_reruns(plan, largest, seed, workers, rerunner)


def tables_dirs(root: str | Path) -> list[Path]:
    """The sub-roots of a study root that hold a ``tables/`` folder. Introduced in notebook 06."""
    return [Path(root) / sub for sub in SUB_ROOTS if (Path(root) / sub / "tables").is_dir()]
