"""The paper's Table I and Table II from the kit's result files, as Markdown, LaTeX and JSON.

- **Table I** lists the paper's cited rows (marked "reported by the paper", never run here)
  and the kit's own runs of the baseline and full T²-Nav on its dataset, one pair of rows
  per perception.
- **Table II** lists the four configurations (baseline, +TeRM, +TSLC, full): the paper's
  numbers (rows mapped as explained in :mod:`t2nav.evaluation.reporting.cited`) beside the
  kit's under
  both perceptions side by side (learned, then oracle), with N and the number of houses, 95%
  percentile-bootstrap intervals for SR and SPL at 1.0 m and the kit's paired difference to
  its own baseline under the same perception: its interval resamples houses
  (:func:`~t2nav.evaluation.reporting.stats.clustered_difference`), the episode-level one
  stands beside it.
- Stop kinds, the 0.2 m and 0.1 m metrics and loop-detection precision / recall per
  configuration are :mod:`t2nav.evaluation.reporting.stops_loops`; where each module helps is
  :mod:`t2nav.evaluation.reporting.module_effects`; why episodes fail, and which failures each
  module fixes, :mod:`t2nav.evaluation.reporting.failures`; what the split can resolve
  (smallest detectable Δ at 80% power) is :mod:`t2nav.evaluation.reporting.power`; Table
  II's appendix (final guesses off) is :mod:`t2nav.evaluation.reporting.appendix`; the stops'
  targets are :mod:`t2nav.evaluation.reporting.targets`; redundant exploration and the
  agent map's known area per configuration are :mod:`t2nav.evaluation.reporting.redundancy`.

Result files: ``<run dir>/<perception>/<config>.jsonl`` (:mod:`t2nav.evaluation.runs.folders`).
Every number in a kit row is computed from those lines; a configuration without a file is
left out, never filled in. Every table's caption names its split, episode and house counts,
the commit of its lines and its interval kind
(:mod:`t2nav.evaluation.reporting.provenance_caption`), all read from the lines.
:func:`write_tables` also writes ``params.json``: the arguments (dataset, resamples, seed,
perceptions), from which ``t2nav provenance check`` regenerates the tables byte for byte, and
the commit the tables were generated at, whether its tree was clean and the command.

Introduced in notebook 06.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from t2nav.evaluation.reporting.appendix import table_two_appendix
from t2nav.evaluation.reporting.cited import (
    TABLE1_CITED,
    TABLE1_CITED_NOTE,
    TABLE1_LATER,
    TABLE2_LABEL_NOTE,
    TABLE2_PAPER,
)
from t2nav.evaluation.reporting.failures import failures_table, transitions_table
from t2nav.evaluation.reporting.headroom import (
    HEADROOM_PERCEPTION,
    has_oracle_runs,
    headroom_table,
    load_headroom,
)
from t2nav.evaluation.reporting.module_effects import module_effects
from t2nav.evaluation.reporting.power import power_table
from t2nav.evaluation.reporting.provenance_caption import bootstrap_intervals, provenance_of
from t2nav.evaluation.reporting.redundancy import has_redundancy, redundancy_table
from t2nav.evaluation.reporting.stats import clustered_difference, summarize
from t2nav.evaluation.reporting.stops_loops import stops_and_loops
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.reporting.targets import targets
from t2nav.evaluation.runs.folders import CONFIGS, by_perception, load_perceptions, load_runs
from t2nav.evaluation.runs.gitinfo import RunProvenance, run_provenance
from t2nav.evaluation.runs.lines import line_key

__all__ = ["CONFIGS", "load_runs", "module_effects", "table_one", "table_two", "write_tables"]

#: Name of the parameter file beside the tables.
PARAMS_FILE = "params.json"


def _dataset_label(lines: Sequence[dict[str, Any]]) -> str:
    splits = sorted({str(ln.get("split", "?")) for ln in lines})
    return "/".join(splits)


def _source(dataset: str, lines: Sequence[dict[str, Any]]) -> str:
    label = _dataset_label(lines)
    return label if label.startswith(f"{dataset}/") else f"{dataset} {label}"


def _kit_cells(lines, n_resamples: int, seed: int) -> dict[str, str]:
    s = summarize(lines, n_resamples=n_resamples, seed=seed)
    keys = ("success_1m", "spl_1m", "success_0p2m", "spl_0p2m", "success_0p1m", "spl_0p1m")
    return {k: s[k].fmt(1) for k in keys} | {"n": str(s.n)}


def table_one(
    runs: dict[str, list], dataset: str = "embedded", n_resamples: int = 10_000, seed: int = 0
) -> Table:
    """Table I: the paper's cited rows plus the kit's baseline and full T²-Nav rows.

    Parameters
    ----------
    runs : {perception: {config: result lines}}
        (:func:`~t2nav.evaluation.runs.folders.load_perceptions`) or one run's
        {config: result lines}
    dataset : str, how to name the kit's dataset in the source column

    Introduced in notebook 06.
    """
    cols = [
        "Method",
        "Training-free",
        "Input",
        "SR ↑",
        "SPL ↑",
        "SR@0.2m",
        "SPL@0.2m",
        "SR@0.1m",
        "SPL@0.1m",
        "N",
        "Success at",
        "Pre-explored",
        "Source",
    ]
    marks = {True: "✓", False: "✗", None: "–"}
    rows = []
    for r in (*TABLE1_CITED, *TABLE1_LATER):
        dist = "–" if r.success_distance_m is None else f"{r.success_distance_m:.1f} m"
        yes_no = {True: "yes", False: "no", None: "–"}[r.pre_explored]
        rows.append(
            [r.method, marks[r.training_free], r.inputs, f"{r.sr:.1f}", f"{r.spl:.1f}"]
            + ["–", "–", "–", "–", "–", dist, yes_no, r.source]
        )
    # supervised | training-free | pre-explored (MG-Nav's collection) | this kit
    midrules = [6, len(TABLE1_CITED), len(rows)]
    names = {"baseline": "Baseline (UniGoal-like), this kit", "full": "T²-Nav, this kit"}
    for perception, p_runs in by_perception(runs).items():
        for cfg in ("baseline", "full"):
            if cfg not in p_runs:
                continue
            c = _kit_cells(p_runs[cfg], n_resamples, seed)
            rows.append(
                [
                    f"{names[cfg]}, {perception} perception",
                    "✓",
                    "RGBD++",
                    c["success_1m"],
                    c["spl_1m"],
                    c["success_0p2m"],
                    c["spl_0p2m"],
                    c["success_0p1m"],
                    c["spl_0p1m"],
                    c["n"],
                    "1.0 m",
                    "no",
                    f"run by this kit ({_source(dataset, p_runs[cfg])})",
                ]
            )
    notes = [
        TABLE1_CITED_NOTE,
        "Kit rows: mean in percent with a 95% percentile-bootstrap interval over episodes "
        f"({n_resamples} resamples, seed {seed}); SR/SPL columns use success within 1.0 m, as the "
        "paper and UniGoal do; the 0.2 m columns habitat-lab's default success distance"
        " (IEVE's), the 0.1 m columns habitat-lab's InstanceImageNav benchmark's (Mod-IIN's).",
        "The kit's rows come from its own houses, with the perception the row names (oracle:"
        " exact masks and labels from the world; learned: the kit's detector on RGB, no world"
        " ids); they are not comparable number for number with the HM3D rows above.",
    ]
    caption = "Table I: instance-image navigation (SR / SPL, %)"
    intervals = bootstrap_intervals(n_resamples, seed, means="kit rows' SR / SPL", delta=None)
    prov = provenance_of(runs, ("baseline", "full"), intervals)
    return Table(cols, rows, caption, notes, midrules, "lccrrrrrrrrcl", True, prov)


def table_two(runs: dict, n_resamples: int = 10_000, seed: int = 0) -> Table:
    """Table II: the four configurations, the paper's numbers beside the kit's under each
    perception (side by side), with paired Δ to the kit's baseline of the same perception.

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}

    Introduced in notebook 06.
    """
    per = by_perception(runs)
    cols = ["Configuration", "Paper SR", "Paper SPL"]
    for p in per:
        cols += [f"N ({p})", f"Houses ({p})", f"SR ({p})", f"SPL ({p})"]
        cols += [f"ΔSR ({p})", f"ΔSR ep. ({p})", f"ΔSPL ({p})", f"ΔSPL ep. ({p})"]
    rows = []
    for paper in TABLE2_PAPER:
        label = paper.label
        if paper.label_short is not None:
            label = f"{paper.label} (printed '{paper.label_short}')"
        row = [label, f"{paper.sr:.2f}", f"{paper.spl:.2f}"]
        for p_runs in per.values():
            lines, base = p_runs.get(paper.config), p_runs.get("baseline")
            if lines is None:
                row += ["0", "–", "not run", "not run", "–", "–", "–", "–"]
                continue
            c = _kit_cells(lines, n_resamples, seed)
            houses = str(len({ln["scene_id"] for ln in lines}))
            deltas = ["–"] * 4
            if base is not None and paper.config != "baseline":
                deltas = []
                for field in ("success_1m", "spl_1m"):
                    d = clustered_difference(lines, base, field, 0.95, n_resamples, seed)
                    deltas += [d.houses.signed(), d.episodes.interval()]
            row += [c["n"], houses, c["success_1m"], c["spl_1m"], *deltas]
        rows.append(row)
    notes = [
        TABLE2_LABEL_NOTE,
        "Paper: 200 HM3D episodes, success within 1.0 m, no intervals given. Kit: success"
        " within 1.0 m, mean in percent with 95% percentile-bootstrap intervals over episodes"
        f" ({n_resamples} resamples, seed {seed}); Δ is the paired difference to the kit's"
        " baseline with the same perception, on the same episodes. Δ's interval resamples"
        " houses (scene_id), keeping each house's episodes and their pairing, because houses"
        " differ more than episodes of one house do; 'ep.' is the episode-level interval of"
        " the same Δ, for comparison. Houses = the number of houses the episodes come from.",
        "Perception: learned = the kit's detector on RGB (the world renders no ids); oracle ="
        " exact masks and labels from the world's id pass (perfect detection only: it bounds"
        " neither recognition nor exploration).",
    ]
    ids = {
        (p, c): frozenset(line_key(ln) for ln in lines)
        for p, p_runs in per.items()
        for c, lines in p_runs.items()
    }
    if len(set(ids.values())) > 1:
        notes.append("Warning: the kit's runs were not all made on the same episodes.")
    caption = "Table II: ablation of TeRM and TSLC under learned and oracle perception (%)"
    prov = provenance_of(runs, CONFIGS, bootstrap_intervals(n_resamples, seed))
    return Table(cols, rows, caption, notes, [3], wide=True, provenance=prov)


def write_tables(
    results_dir: str | Path,
    out_dir: str | Path,
    dataset: str = "embedded",
    n_resamples: int = 10_000,
    seed: int = 0,
    perceptions: Sequence[str] | None = None,
    command: Sequence[str] | None = None,
    generated_at: RunProvenance | None = None,
) -> list[Path]:
    """Write Table I, Table II, ``stops_loops``, ``failures``, ``module_effects``,
    ``failure_transitions``, ``power``, ``table2_appendix`` (when a ``full-noguess`` run is
    present), ``targets``, ``redundancy`` (when lines carry the redundancy fields, result
    schema 5) and, when the learned runs include component oracles
    (``t2nav reproduce --headroom``), ``headroom`` (:mod:`t2nav.evaluation.reporting.headroom`)
    to ``out_dir``.

    Each table as ``.md``, ``.tex`` and ``.json``, plus :data:`PARAMS_FILE` (the arguments,
    for regeneration, and ``git_commit``, ``tree_clean``, ``command``). ``results_dir`` is a
    run folder (:func:`load_perceptions`); ``perceptions`` keeps only those (default: all
    present). ``command``: the command line that asked for the tables (``["t2nav", "tables",
    ...]``; None from Python). ``generated_at``: the code state to record (default: the
    repository now, changes under ``results_dir`` and ``out_dir`` not counted, as for a run's
    lines).

    Raises
    ------
    ValueError
        If ``results_dir`` holds no result file of any configuration.

    Introduced in notebook 06.
    """
    runs = load_perceptions(results_dir)
    if perceptions is not None:
        runs = {p: r for p, r in runs.items() if p in perceptions}
    if not runs:
        raise ValueError(
            f"results_dir {str(results_dir)!r} holds no <config>.jsonl result file"
            " (nor <perception>/<config>.jsonl)"
        )
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    tables = [
        ("table1", table_one(runs, dataset, n_resamples, seed)),
        ("table2", table_two(runs, n_resamples, seed)),
        ("stops_loops", stops_and_loops(runs)),
        ("failures", failures_table(runs)),
    ]
    if any(len(r) > 1 for r in runs.values()):
        tables.append(("module_effects", module_effects(runs, n_resamples, seed)))
        tables.append(("failure_transitions", transitions_table(runs)))
    if any("baseline" in r and len(r) > 1 for r in runs.values()):
        tables.append(("power", power_table(runs)))
    if any("full-noguess" in r for r in runs.values()):
        tables.append(("table2_appendix", table_two_appendix(runs, n_resamples, seed)))
    tables.append(("targets", targets(runs)))
    if has_redundancy(runs):
        tables.append(("redundancy", redundancy_table(runs, n_resamples, seed)))
    headroom = load_headroom(results_dir)
    wanted = perceptions is None or HEADROOM_PERCEPTION in perceptions
    if wanted and has_oracle_runs(headroom):
        tables.append(("headroom", headroom_table(headroom, n_resamples, seed)))
    for name, table in tables:
        for ext, text in (
            ("md", table.to_markdown()),
            ("tex", table.to_latex()),
            ("json", table.to_json()),
        ):
            path = out_dir / f"{name}.{ext}"
            path.write_text(text, encoding="utf-8")
            written.append(path)
    if generated_at is None:
        generated_at = run_provenance([results_dir, out_dir])
    params = {
        "dataset": dataset,
        "n_resamples": int(n_resamples),
        "seed": int(seed),
        "perceptions": None if perceptions is None else list(perceptions),
        "git_commit": generated_at.git_commit,
        "tree_clean": generated_at.tree_clean,
        "command": None if command is None else [str(a) for a in command],
    }
    path = out_dir / PARAMS_FILE
    path.write_text(json.dumps(params, sort_keys=True) + "\n", encoding="utf-8")
    written.append(path)
    return written


def check_tables(run_dir: str | Path) -> list[str]:
    """Problems where ``<run_dir>/tables`` does not regenerate byte for byte.

    The tables are regenerated from the lines with the arguments of their ``params.json``,
    whose record of when they were generated (commit, tree, command) is carried over.

    Introduced in notebook 06.
    """
    shipped = Path(run_dir) / "tables"
    params_path = shipped / PARAMS_FILE
    if not params_path.is_file():
        return [f"{params_path}: missing (the tables' arguments), cannot regenerate"]
    params: dict[str, Any] = json.loads(params_path.read_text(encoding="utf-8"))
    absent = [k for k in ("git_commit", "tree_clean", "command") if k not in params]
    if absent:
        said = ", ".join(absent)
        return [f"{params_path}: no {said} (where the tables come from): rerun t2nav tables"]
    with tempfile.TemporaryDirectory() as tmp:
        write_tables(
            run_dir,
            tmp,
            params["dataset"],
            params["n_resamples"],
            params["seed"],
            params.get("perceptions"),
            params["command"],
            RunProvenance(params["git_commit"], params["tree_clean"]),
        )
        fresh = {p.name: p.read_bytes() for p in Path(tmp).iterdir()}
    old = {p.name: p.read_bytes() for p in shipped.iterdir() if p.is_file()}
    problems = [
        f"{shipped / n}: not regenerated from the lines" for n in sorted(set(old) - set(fresh))
    ]
    problems += [f"{shipped / n}: missing" for n in sorted(set(fresh) - set(old))]
    problems += [
        f"{shipped / n}: differs from the table regenerated from the lines"
        for n in sorted(set(old) & set(fresh))
        if old[n] != fresh[n]
    ]
    return problems
