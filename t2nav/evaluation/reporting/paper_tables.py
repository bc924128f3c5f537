"""The paper's Table I and Table II from the kit's result files, as Markdown, LaTeX and JSON.

- **Table I** lists the paper's cited rows (marked "reported by the paper", never run here)
  and the kit's own runs of the baseline and full T²-Nav on its dataset, one pair of rows
  per perception.
- **Table II** lists the four configurations (baseline, +TeRM, +TSLC, full): the paper's
  numbers (rows mapped as explained in :mod:`t2nav.evaluation.reporting.cited`) beside the
  kit's under
  both perceptions side by side (learned, then oracle), with N, 95% percentile-bootstrap
  intervals for SR and SPL at 1.0 m and the kit's paired difference to its own baseline
  under the same perception.
- Stop kinds, the 0.1 m metrics and loop-detection precision / recall per configuration are
  :mod:`t2nav.evaluation.reporting.stops_loops`; where each module helps is
  :mod:`t2nav.evaluation.reporting.module_effects`.

Result files: ``<run dir>/<perception>/<config>.jsonl`` (:mod:`t2nav.evaluation.runs.folders`).
Every number in a kit row is computed from those lines; a configuration without a file is
left out, never filled in. :func:`write_tables` also writes ``params.json`` (dataset,
resamples, seed), from which ``t2nav provenance check`` regenerates the tables byte for byte.

Introduced in notebook 06.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from t2nav.evaluation.reporting.cited import (
    TABLE1_CITED,
    TABLE1_CITED_NOTE,
    TABLE2_LABEL_NOTE,
    TABLE2_PAPER,
)
from t2nav.evaluation.reporting.headroom import (
    HEADROOM_PERCEPTION,
    has_oracle_runs,
    headroom_table,
    load_headroom,
)
from t2nav.evaluation.reporting.module_effects import module_effects
from t2nav.evaluation.reporting.stats import paired_difference, summarize
from t2nav.evaluation.reporting.stops_loops import stops_and_loops
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import CONFIGS, by_perception, load_perceptions, load_runs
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
    return {k: s[k].fmt(1) for k in ("success_1m", "spl_1m", "success_0p1m", "spl_0p1m")} | {
        "n": str(s.n)
    }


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
        "SR@0.1m",
        "SPL@0.1m",
        "N",
        "Source",
    ]
    rows = []
    for r in TABLE1_CITED:
        rows.append(
            [
                r.method,
                "✓" if r.training_free else "✗",
                r.inputs,
                f"{r.sr:.1f}",
                f"{r.spl:.1f}",
                "–",
                "–",
                "–",
                "reported by the paper (HM3D)",
            ]
        )
    midrules = [6, len(rows)]  # supervised | training-free | this kit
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
                    c["success_0p1m"],
                    c["spl_0p1m"],
                    c["n"],
                    f"run by this kit ({_source(dataset, p_runs[cfg])})",
                ]
            )
    notes = [
        TABLE1_CITED_NOTE,
        "Kit rows: mean in percent with a 95% percentile-bootstrap interval over episodes "
        f"({n_resamples} resamples, seed {seed}); SR/SPL columns use success within 1.0 m, as the "
        "paper does; the 0.1 m columns use habitat-lab's benchmark success distance.",
        "The kit's rows come from its own houses, with the perception the row names (oracle:"
        " exact masks and labels from the world; learned: the kit's detector on RGB, no world"
        " ids); they are not comparable number for number with the HM3D rows above.",
    ]
    caption = "Table I: instance-image navigation (SR / SPL, %)"
    return Table(cols, rows, caption, notes, midrules, align="lccrrrrrl", wide=True)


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
        cols += [f"N ({p})", f"SR ({p})", f"SPL ({p})", f"ΔSR ({p})", f"ΔSPL ({p})"]
    rows = []
    for paper in TABLE2_PAPER:
        label = paper.label
        if paper.label_short is not None:
            label = f"{paper.label} (printed '{paper.label_short}')"
        row = [label, f"{paper.sr:.2f}", f"{paper.spl:.2f}"]
        for p_runs in per.values():
            lines, base = p_runs.get(paper.config), p_runs.get("baseline")
            if lines is None:
                row += ["0", "not run", "not run", "–", "–"]
                continue
            c = _kit_cells(lines, n_resamples, seed)
            dsr_s = dspl_s = "–"
            if base is not None and paper.config != "baseline":
                kw = {"n_resamples": n_resamples, "seed": seed}
                dsr_s = paired_difference(lines, base, "success_1m", **kw).signed()
                dspl_s = paired_difference(lines, base, "spl_1m", **kw).signed()
            row += [c["n"], c["success_1m"], c["spl_1m"], dsr_s, dspl_s]
        rows.append(row)
    notes = [
        TABLE2_LABEL_NOTE,
        "Paper: 200 HM3D episodes, success within 1.0 m, no intervals given. Kit: success"
        " within 1.0 m, mean in percent with 95% percentile-bootstrap intervals"
        f" ({n_resamples} resamples, seed {seed}); Δ is the paired difference to the kit's"
        " baseline with the same perception, on the same episodes.",
        "Perception: learned = the kit's detector on RGB (the world renders no ids); oracle ="
        " exact masks and labels from the world's id pass (an upper bound).",
    ]
    ids = {
        (p, c): frozenset(line_key(ln) for ln in lines)
        for p, p_runs in per.items()
        for c, lines in p_runs.items()
    }
    if len(set(ids.values())) > 1:
        notes.append("Warning: the kit's runs were not all made on the same episodes.")
    caption = "Table II: ablation of TeRM and TSLC under learned and oracle perception (%)"
    return Table(cols, rows, caption, notes, [3], wide=True)


def write_tables(
    results_dir: str | Path,
    out_dir: str | Path,
    dataset: str = "embedded",
    n_resamples: int = 10_000,
    seed: int = 0,
    perceptions: Sequence[str] | None = None,
) -> list[Path]:
    """Write Table I, Table II, ``stops_loops``, ``module_effects`` and, when the learned
    runs include component oracles (``t2nav reproduce --headroom``), ``headroom``
    (:mod:`t2nav.evaluation.reporting.headroom`) to ``out_dir``.

    Each table as ``.md``, ``.tex`` and ``.json``, plus :data:`PARAMS_FILE` (the arguments,
    for regeneration). ``results_dir`` is a run folder (:func:`load_perceptions`);
    ``perceptions`` keeps only those (default: all present).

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
    ]
    if any(len(r) > 1 for r in runs.values()):
        tables.append(("module_effects", module_effects(runs, n_resamples, seed)))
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
    params = {
        "dataset": dataset,
        "n_resamples": int(n_resamples),
        "seed": int(seed),
        "perceptions": None if perceptions is None else list(perceptions),
    }
    path = out_dir / PARAMS_FILE
    path.write_text(json.dumps(params, sort_keys=True) + "\n", encoding="utf-8")
    written.append(path)
    return written


def check_tables(run_dir: str | Path) -> list[str]:
    """Problems where ``<run_dir>/tables`` does not regenerate byte for byte.

    Introduced in notebook 06.
    """
    shipped = Path(run_dir) / "tables"
    params_path = shipped / PARAMS_FILE
    if not params_path.is_file():
        return [f"{params_path}: missing (the tables' arguments), cannot regenerate"]
    params: dict[str, Any] = json.loads(params_path.read_text(encoding="utf-8"))
    with tempfile.TemporaryDirectory() as tmp:
        write_tables(
            run_dir,
            tmp,
            params["dataset"],
            params["n_resamples"],
            params["seed"],
            params.get("perceptions"),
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
