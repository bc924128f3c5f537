"""Result files of one run folder, by perception and configuration.

A run folder (``t2nav reproduce``'s ``results/<label>_<split>/``) holds
``<perception>/<config>.jsonl``; a single run may also be a flat folder of
``<config>.jsonl``. Every reader checks that a file holds one configuration hash, one
perception and lines of a readable result schema (4 or 5).

Introduced in notebook 06.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from t2nav.agent.config import ABLATIONS, APPENDIX
from t2nav.evaluation.runs.files import read_results
from t2nav.perception.components import PERCEPTIONS

#: Table II's four configurations.
CONFIGS = ABLATIONS

#: The configurations of Table II's appendix (``full-noguess``: final guesses off).
APPENDIX_CONFIGS = tuple(APPENDIX)

#: Every configuration a run folder may hold, in table order.
RUN_CONFIGS = CONFIGS + APPENDIX_CONFIGS

#: Order of the perceptions in the tables: the kit's detector first, the oracle (its upper
#: bound) beside it.
TABLE_ORDER = ("learned", "oracle")


def load_runs(results_dir: str | Path, configs: Sequence[str] = RUN_CONFIGS) -> dict[str, list]:
    """Read ``<results_dir>/<config>.jsonl`` for each configuration that has a file.

    Raises
    ------
    ValueError
        If a file mixes configuration hashes or perceptions, names another configuration,
        or holds lines of an unreadable result schema.

    Introduced in notebook 06.
    """
    results_dir = Path(results_dir)
    runs: dict[str, list[dict[str, Any]]] = {}
    for name in configs:
        path = results_dir / f"{name}.jsonl"
        lines = read_results(path)
        if not lines:
            continue
        for field in ("config_hash", "perception"):
            values = sorted({str(ln[field]) for ln in lines})
            if len(values) > 1:
                raise ValueError(
                    f"{path}: lines from {len(values)} configurations: {field} {values}"
                )
        names = sorted({ln["config"] for ln in lines})
        if names != [name]:
            raise ValueError(f"{path}: expected config {name!r}, lines say {names}")
        runs[name] = lines
    return runs


def load_perceptions(run_dir: str | Path, configs: Sequence[str] = RUN_CONFIGS) -> dict[str, dict]:
    """``{perception: {config: lines}}`` of a run folder.

    ``run_dir`` holds ``<perception>/<config>.jsonl`` (the layout of ``t2nav reproduce``) or,
    for a single run, ``<config>.jsonl`` itself (its perception read from its lines).

    Raises
    ------
    ValueError
        If a ``<perception>/`` folder holds lines of another perception, or both layouts
        are present.

    Introduced in notebook 06.
    """
    run_dir = Path(run_dir)
    flat = load_runs(run_dir, configs)
    nested = [p for p in PERCEPTIONS if any((run_dir / p / f"{c}.jsonl").exists() for c in configs)]
    if flat and nested:
        raise ValueError(
            f"{run_dir}: holds both <config>.jsonl and {nested[0]}/<config>.jsonl "
            "result files; move one of them away"
        )
    if flat:
        return by_perception(flat)
    out = {}
    for p in PERCEPTIONS:
        runs = load_runs(run_dir / p, configs)
        if not runs:
            continue
        said = sorted({ln["perception"] for lines in runs.values() for ln in lines})
        if said != [p]:
            raise ValueError(f"{run_dir / p}: lines say perception {said}, not {p!r}")
        out[p] = runs
    return out


def by_perception(runs: dict) -> dict[str, dict]:
    """``{perception: {config: lines}}`` from either that or one run's ``{config: lines}``.

    Raises
    ------
    ValueError
        If one run's configurations differ in perception.

    Introduced in notebook 06.
    """
    if runs and set(runs) <= set(PERCEPTIONS) and all(isinstance(v, dict) for v in runs.values()):
        return {p: runs[p] for p in TABLE_ORDER if p in runs}
    said = sorted({str(ln.get("perception")) for lines in runs.values() for ln in lines})
    if len(said) > 1:
        raise ValueError(f"configurations of one run differ in perception: {said}")
    return {said[0]: runs} if said else {}
