"""Table II on both explorers, from a study, and the writer of a study's tables.

:func:`table_two_explorers` gives one block of rows per explorer: ``unigoal`` first (UniGoal's
frontier choice, the paper's comparison: the headline), then ``kit`` (the kit's explorer, the
stronger baseline). Each block has its baseline, + TeRM, + TSLC and T²-Nav with the readings
chosen on train, then the same three with today's readings (benchmark v3's:
:data:`~t2nav.evaluation.runs.study.TODAY`) as extra rows; a today's row is left out where it is
the chosen row's file. Which file fills a row is read from the files' resolved YAML, never from
their names. The paper's numbers stand beside them in both readings of its labels
(:func:`~t2nav.evaluation.reporting.cited.cited_readings`), marked as cited.

The single-explorer Table II of a run folder (benchmark v3's shipped lines, explorer ``kit``)
stays :func:`t2nav.evaluation.reporting.paper_tables.table_two`.

:func:`write_study_tables` writes ``specification``
(:mod:`~t2nav.evaluation.reporting.specification`) and ``table2_explorers`` with
:data:`PARAMS_FILE`, from which :func:`check_study_tables`
regenerates them byte for byte.

Introduced in notebook 08.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from t2nav.evaluation.reporting.cited import TABLE2_PAPER, cited_readings, readings_note
from t2nav.evaluation.reporting.provenance_caption import bootstrap_intervals, provenance_of
from t2nav.evaluation.reporting.specification import (
    check_same_episodes,
    chosen_values,
    run_names,
    specification_csv,
    specification_rows,
    specification_table,
    study_runs,
)
from t2nav.evaluation.reporting.stats import clustered_difference, summarize
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import TABLE_ORDER
from t2nav.evaluation.runs.gitinfo import RunProvenance, run_provenance
from t2nav.evaluation.runs.study import TODAY, StudyFile, load_study

__all__ = ["check_study_tables", "table_two_explorers", "write_study_tables"]

#: Name of the parameter file beside a study's tables.
PARAMS_FILE = "study_params.json"

#: Each block's label.
BLOCKS = {"unigoal": "unigoal (headline)", "kit": "kit (stronger baseline)"}

#: Table II's rows: (paper config, module, label, which readings).
ROWS = (
    ("baseline", "baseline", "Baseline", None),
    ("term", "TeRM", "+ TeRM", "chosen"),
    ("tslc", "TSLC", "+ TSLC", "chosen"),
    ("full", "both", "T²-Nav (TeRM + TSLC)", "chosen"),
    ("term", "TeRM", "+ TeRM, today's reading", "today"),
    ("tslc", "TSLC", "+ TSLC, today's reading", "today"),
    ("full", "both", "T²-Nav, today's readings", "today"),
)


def row_file(
    files: Sequence[StudyFile], module: str, wanted: Mapping[str, Any] | None
) -> StudyFile | None:
    """The one file of ``files`` (one explorer and perception) running ``module`` with the
    values ``wanted`` (None: the baseline); loops-oracle files never fill a row.

    Raises
    ------
    ValueError
        More than one file fits (the message names them).

    Introduced in notebook 08.
    """
    found = [
        f
        for f in files
        if f.module == module
        and f.agent.loop_mode() != "oracle"
        and (wanted is None or f.matches(wanted))
    ]
    if len(found) > 1:
        listed = ", ".join(str(f.path) for f in found)
        raise ValueError(
            f"several files fit Table II's {module} row {dict(wanted or {})}: {listed}"
        )
    return found[0] if found else None


def _same(a: dict, b: dict | None) -> bool:
    return b is not None and all(a[p] is b[p] for p in a)


def _paper_cells(config: str, readings: str | None) -> list[str]:
    if readings == "today":
        return ["–"] * 4
    by = {r.config: r for r in TABLE2_PAPER}
    if config in ("baseline", "full"):
        return [f"{by[config].sr:.2f}", f"{by[config].spl:.2f}"] * 2
    gains = cited_readings()
    return [f"{x:+.1f}" for kind in ("text", "labels") for x in gains[kind][config]]


def _kit_cells(f: StudyFile | None, base: StudyFile | None, n_resamples: int, seed: int):
    if f is None:
        return ["0", "–", "not run", "not run", "–", "–", "–", "–"]
    s = summarize(f.lines, n_resamples=n_resamples, seed=seed)
    houses = str(len({ln["scene_id"] for ln in f.lines}))
    cells = [str(s.n), houses, s["success_1m"].fmt(1), s["spl_1m"].fmt(1)]
    if base is None or f is base:
        return cells + ["–"] * 4
    check_same_episodes(f, base)
    for field in ("success_1m", "spl_1m"):
        d = clustered_difference(f.lines, base.lines, field, 0.95, n_resamples, seed)
        cells += [d.houses.signed(), d.episodes.interval()]
    return cells


def chosen_note(selection: Mapping[str, Any] | None) -> str:
    """Which files fill the chosen rows, naming the chosen values. Introduced in notebook 08."""
    if selection is None:
        return "No train selection record given: the rows of the chosen readings are left out."
    said = chosen_values(selection)
    return (
        f"+ TeRM, + TSLC and T²-Nav run the readings chosen on train ({said}): each row is the"
        " file of that module that runs every chosen value of its modules."
    )


def table_two_explorers(
    study: str | Path | Sequence[StudyFile],
    selection: Mapping[str, Any] | None = None,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> Table:
    """Table II with one block per explorer (see the module docstring).

    Parameters
    ----------
    study : a study root or its files (:func:`~t2nav.evaluation.runs.study.load_study`)
    selection : the chosen values (dotted agent field -> value); None leaves the chosen rows
        out

    Introduced in notebook 08.
    """
    files = load_study(study) if isinstance(study, (str, Path)) else list(study)
    perceptions = [p for p in TABLE_ORDER if any(f.perception == p for f in files)]
    cols = ["Explorer", "Configuration", "Reading (detection)"]
    cols += ["Cited SR (text)", "Cited SPL (text)", "Cited SR (labels)", "Cited SPL (labels)"]
    for p in perceptions:
        cols += [f"N ({p})", f"Houses ({p})", f"SR ({p})", f"SPL ({p})"]
        cols += [f"ΔSR ({p})", f"ΔSR ep. ({p})", f"ΔSPL ({p})", f"ΔSPL ep. ({p})"]
    rows, midrules, used = [], [], []
    for explorer in dict.fromkeys(f.explorer for f in files):
        midrules.append(len(rows))
        mine = {
            p: [f for f in files if (f.explorer, f.perception) == (explorer, p)]
            for p in perceptions
        }
        bases = {p: row_file(mine[p], "baseline", None) for p in perceptions}
        chosen = {}
        for config, module, label, readings in ROWS:
            if readings == "chosen" and selection is None:
                continue
            wanted = {"chosen": selection, "today": TODAY}.get(readings or "")
            got = {p: row_file(mine[p], module, wanted) for p in perceptions}
            if readings == "chosen":
                chosen[module] = got
            elif readings == "today" and _same(got, chosen.get(module)):
                continue  # today's reading is the chosen one: its row is above
            if all(f is None for f in got.values()):
                continue
            first = next(f for f in got.values() if f is not None)
            reading = first.reading + ("" if first.detection == "–" else f" ({first.detection})")
            row = [BLOCKS.get(explorer, explorer), label, reading, *_paper_cells(config, readings)]
            for p in perceptions:
                row += _kit_cells(got[p], bases[p], n_resamples, seed)
            used += [f for f in got.values() if f is not None]
            rows.append(row)
    notes = [
        readings_note(),
        chosen_note(selection),
        "Kit: success within 1.0 m, mean in percent with 95% percentile-bootstrap intervals over"
        f" episodes ({n_resamples} resamples, seed {seed}); Δ is paired against the baseline of"
        " the same explorer and perception, on the same episodes, its interval resampling whole"
        " houses ('ep.': the episode-level interval). Today's readings: TeRM frame_mean, loop"
        " response blacklist with cumulative signatures (benchmark v3's). unigoal: UniGoal's"
        " frontier choice (the paper's baseline); kit: the kit's explorer, which already avoids"
        " loops (the stronger baseline). Each row's file is found from its resolved YAML.",
    ]
    caption = "Table II on both explorers: ablation of TeRM and TSLC (%)"
    used = list(dict.fromkeys(used))
    intervals = bootstrap_intervals(n_resamples, seed)
    prov = provenance_of(study_runs(used), run_names(used), intervals)
    align = "lll" + "r" * (len(cols) - 3)
    return Table(cols, rows, caption, notes, midrules, align, True, prov)


def write_study_tables(
    study: str | Path,
    out_dir: str | Path,
    selection: Mapping[str, Any] | None = None,
    n_resamples: int = 10_000,
    seed: int = 0,
    command: Sequence[str] | None = None,
    generated_at: RunProvenance | None = None,
) -> list[Path]:
    """Write ``specification`` (``.md``, ``.tex``, ``.json``, ``.csv``) and
    ``table2_explorers`` (``.md``, ``.tex``, ``.json``) of the study root ``study`` to
    ``out_dir``, and :data:`PARAMS_FILE` (the selection, resamples, seed, and the commit, tree
    and command the tables were written by).

    Introduced in notebook 08.
    """
    files = load_study(study)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    spec = specification_table(files, selection, n_resamples, seed)
    table2 = table_two_explorers(files, selection, n_resamples, seed)
    texts = {
        "specification.csv": specification_csv(
            specification_rows(files, selection, n_resamples, seed)
        ),
    }
    for name, table in (("specification", spec), ("table2_explorers", table2)):
        texts[f"{name}.md"] = table.to_markdown()
        texts[f"{name}.tex"] = table.to_latex()
        texts[f"{name}.json"] = table.to_json()
    if generated_at is None:
        generated_at = run_provenance([study, out_dir])
    params = {
        "selection": None if selection is None else dict(selection),
        "n_resamples": int(n_resamples),
        "seed": int(seed),
        "git_commit": generated_at.git_commit,
        "tree_clean": generated_at.tree_clean,
        "command": None if command is None else [str(a) for a in command],
    }
    texts[PARAMS_FILE] = json.dumps(params, sort_keys=True) + "\n"
    written = []
    for name in sorted(texts):
        path = out_dir / name
        path.write_text(texts[name], encoding="utf-8")
        written.append(path)
    return written


def check_study_tables(study: str | Path, tables_dir: str | Path | None = None) -> list[str]:
    """Problems where a study's tables (default ``<study>/tables``) do not regenerate byte for
    byte from its lines with the arguments of their :data:`PARAMS_FILE`.

    Introduced in notebook 08.
    """
    shipped = Path(tables_dir) if tables_dir is not None else Path(study) / "tables"
    params_path = shipped / PARAMS_FILE
    if not params_path.is_file():
        return [f"{params_path}: missing (the tables' arguments), cannot regenerate"]
    params: dict[str, Any] = json.loads(params_path.read_text(encoding="utf-8"))
    with tempfile.TemporaryDirectory() as tmp:
        state = RunProvenance(params.get("git_commit"), params.get("tree_clean"))
        write_study_tables(
            study,
            tmp,
            params.get("selection"),
            params["n_resamples"],
            params["seed"],
            params.get("command"),
            state,
        )
        fresh = {p.name: p.read_bytes() for p in Path(tmp).iterdir()}
    old = {p.name: p.read_bytes() for p in shipped.iterdir() if p.is_file()}
    problems = [f"{shipped / n}: missing" for n in sorted(set(fresh) - set(old))]
    problems += [
        f"{shipped / n}: not regenerated from the lines" for n in sorted(set(old) - set(fresh))
    ]
    problems += [
        f"{shipped / n}: differs from the table regenerated from the lines"
        for n in sorted(set(old) & set(fresh))
        if old[n] != fresh[n]
    ]
    return problems
