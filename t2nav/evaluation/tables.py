"""The paper's Table I and Table II from the kit's result files, as Markdown and LaTeX.

- **Table I** lists the paper's cited rows (marked "reported by the paper", never run here)
  and the kit's own runs of the baseline and full T²-Nav on its dataset.
- **Table II** lists the four configurations (baseline, +TeRM, +TSLC, full): the paper's
  numbers (rows mapped as explained in :mod:`t2nav.evaluation.cited`) beside the kit's, with N,
  95% percentile-bootstrap intervals for SR and SPL at 1.0 m and 0.1 m, and the kit's paired
  difference to its own baseline.

Result files live in one folder, one file per configuration: ``<dir>/<config>.jsonl``
(:func:`load_runs`). Every number in a kit row is computed from those lines; a configuration
without a file is left out, never filled in.

Introduced in notebook 05.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from t2nav.evaluation.cited import (
    TABLE1_CITED,
    TABLE1_CITED_NOTE,
    TABLE2_LABEL_NOTE,
    TABLE2_PAPER,
)
from t2nav.evaluation.results import line_key, read_results
from t2nav.evaluation.stats import paired_difference, summarize

CONFIGS = ("baseline", "term", "tslc", "full")

_LATEX_SUBS = (
    ("\\", r"\textbackslash{}"),
    ("&", r"\&"),
    ("%", r"\%"),
    ("_", r"\_"),
    ("#", r"\#"),
    ("T²", r"T$^2$"),
    ("Δ", r"$\Delta$"),
    ("↑", r"$\uparrow$"),
    ("–", "--"),
    ("✓", r"\checkmark"),
    ("✗", r"$\times$"),
)


def latex_escape(text: str) -> str:
    """Escape LaTeX specials and map the few non-ASCII symbols the tables use."""
    for a, b in _LATEX_SUBS:
        text = text.replace(a, b)
    return text


@dataclass
class Table:
    """A small table with a caption and notes.

    Attributes
    ----------
    columns : list of str
    rows : list of list of str, each as long as ``columns``
    caption : str
    notes : list of str, printed under the table
    midrules : row indices before which a rule is drawn
    align : one of "l", "c", "r" per column (default: first left, others right)
    wide : bool, LaTeX ``table*`` (spans both columns of a two-column paper)
    """

    columns: list[str]
    rows: list[list[str]]
    caption: str
    notes: list[str] = field(default_factory=list)
    midrules: list[int] = field(default_factory=list)
    align: str = ""
    wide: bool = False

    def __post_init__(self) -> None:
        if not self.align:
            self.align = "l" + "r" * (len(self.columns) - 1)
        if len(self.align) != len(self.columns) or set(self.align) - set("lcr"):
            raise ValueError(f"align must be one of l/c/r per column, got {self.align!r}")
        for i, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise ValueError(f"rows[{i}] has {len(row)} cells, expected {len(self.columns)}")

    def to_markdown(self) -> str:
        """GitHub-flavoured Markdown: caption in bold, the table, then the notes."""
        out = [f"**{self.caption}**", ""]
        out.append("| " + " | ".join(self.columns) + " |")
        marks = {"l": ":---", "c": ":---:", "r": "---:"}
        out.append("|" + "|".join(marks[a] for a in self.align) + "|")
        for row in self.rows:
            out.append("| " + " | ".join(row) + " |")
        if self.notes:
            out.append("")
            out.extend(f"- {n}" for n in self.notes)
        return "\n".join(out) + "\n"

    def to_latex(self) -> str:
        """A booktabs ``table`` environment (needs ``\\usepackage{booktabs}``)."""
        env = "table*" if self.wide else "table"
        out = [rf"\begin{{{env}}}[t]", r"\centering", r"\small"]
        out.append(rf"\begin{{tabular}}{{{self.align}}}")
        out.append(r"\toprule")
        out.append(" & ".join(latex_escape(c) for c in self.columns) + r" \\")
        out.append(r"\midrule")
        for i, row in enumerate(self.rows):
            if i in self.midrules and i > 0:
                out.append(r"\midrule")
            out.append(" & ".join(latex_escape(c) for c in row) + r" \\")
        out.append(r"\bottomrule")
        out.append(r"\end{tabular}")
        caption = " ".join(latex_escape(t.rstrip(".") + ".") for t in [self.caption, *self.notes])
        out.append(rf"\caption{{{caption}}}")
        out.append(rf"\end{{{env}}}")
        return "\n".join(out) + "\n"


def load_runs(results_dir: str | Path, configs: Sequence[str] = CONFIGS) -> dict[str, list]:
    """Read ``<results_dir>/<config>.jsonl`` for each configuration that has a file.

    Raises
    ------
    ValueError
        If a file mixes configuration hashes, or names another configuration.
    """
    results_dir = Path(results_dir)
    runs: dict[str, list[dict[str, Any]]] = {}
    for name in configs:
        path = results_dir / f"{name}.jsonl"
        lines = read_results(path)
        if not lines:
            continue
        hashes = sorted({ln["config_hash"] for ln in lines})
        if len(hashes) > 1:
            raise ValueError(f"{path}: lines from {len(hashes)} configurations {hashes}")
        names = sorted({ln["config"] for ln in lines})
        if names != [name]:
            raise ValueError(f"{path}: expected config {name!r}, lines say {names}")
        runs[name] = lines
    return runs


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
    runs : {config: result lines}, from :func:`load_runs`
    dataset : str, how to name the kit's dataset in the source column

    Introduced in notebook 05.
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
    for cfg in ("baseline", "full"):
        if cfg not in runs:
            continue
        c = _kit_cells(runs[cfg], n_resamples, seed)
        rows.append(
            [
                names[cfg],
                "✓",
                "RGBD++",
                c["success_1m"],
                c["spl_1m"],
                c["success_0p1m"],
                c["spl_0p1m"],
                c["n"],
                f"run by this kit ({_source(dataset, runs[cfg])})",
            ]
        )
    notes = [
        TABLE1_CITED_NOTE,
        "Kit rows: mean in percent with a 95% percentile-bootstrap interval over episodes "
        f"({n_resamples} resamples, seed {seed}); SR/SPL columns use success within 1.0 m, as the "
        "paper does; the 0.1 m columns use habitat-lab's benchmark success distance.",
        "The kit's rows come from its own embedded houses with an oracle detector; they are not"
        " comparable number for number with the HM3D rows above.",
    ]
    caption = "Table I: instance-image navigation (SR / SPL, %)"
    return Table(cols, rows, caption, notes, midrules, align="lccrrrrrl", wide=True)


def table_two(runs: dict[str, list], n_resamples: int = 10_000, seed: int = 0) -> Table:
    """Table II: the four ablation configurations, the paper's numbers beside the kit's.

    Introduced in notebook 05.
    """
    cols = [
        "Configuration",
        "Paper SR",
        "Paper SPL",
        "N",
        "SR@1.0m",
        "SPL@1.0m",
        "ΔSR vs baseline",
        "ΔSPL vs baseline",
        "SR@0.1m",
        "SPL@0.1m",
    ]
    rows = []
    base = runs.get("baseline")
    for p in TABLE2_PAPER:
        label = p.label if p.label_short is None else f"{p.label} (printed '{p.label_short}')"
        row = [label, f"{p.sr:.2f}", f"{p.spl:.2f}"]
        lines = runs.get(p.config)
        if lines is None:
            row += ["0", "not run", "not run", "–", "–", "–", "–"]
        else:
            c = _kit_cells(lines, n_resamples, seed)
            if base is not None and p.config != "baseline":
                dsr = paired_difference(
                    lines, base, "success_1m", n_resamples=n_resamples, seed=seed
                )
                dspl = paired_difference(lines, base, "spl_1m", n_resamples=n_resamples, seed=seed)
                dsr_s, dspl_s = _signed(dsr), _signed(dspl)
            else:
                dsr_s = dspl_s = "–"
            row += [
                c["n"],
                c["success_1m"],
                c["spl_1m"],
                dsr_s,
                dspl_s,
                c["success_0p1m"],
                c["spl_0p1m"],
            ]
        rows.append(row)
    notes = [
        TABLE2_LABEL_NOTE,
        "Paper: 200 HM3D episodes, success within 1.0 m, no intervals given. Kit: mean in percent"
        f" with 95% percentile-bootstrap intervals ({n_resamples} resamples, seed {seed}); Δ is"
        " the paired difference to the kit's baseline on the same episodes.",
    ]
    ids = {cfg: {line_key(ln) for ln in lines} for cfg, lines in runs.items()}
    if len({frozenset(v) for v in ids.values()}) > 1:
        notes.append("Warning: the kit's configurations were not run on the same episodes.")
    caption = "Table II: ablation of TeRM and TSLC (SR / SPL, %)"
    return Table(cols, rows, caption, notes, [3], wide=True)


def _signed(e) -> str:
    return f"{e.mean:+.1f} [{e.low:+.1f}, {e.high:+.1f}]"


def write_tables(
    results_dir: str | Path,
    out_dir: str | Path,
    dataset: str = "embedded",
    n_resamples: int = 10_000,
    seed: int = 0,
) -> list[Path]:
    """Write ``table1``, ``table2`` and ``module_effects`` as ``.md`` and ``.tex`` to ``out_dir``.

    Raises
    ------
    ValueError
        If ``results_dir`` holds no result file of any configuration.
    """
    runs = load_runs(results_dir)
    if not runs:
        raise ValueError(f"results_dir {str(results_dir)!r} holds no <config>.jsonl result file")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    tables = [
        ("table1", table_one(runs, dataset, n_resamples, seed)),
        ("table2", table_two(runs, n_resamples, seed)),
    ]
    if len(runs) > 1:
        tables.append(("module_effects", module_effects(runs, n_resamples, seed)))
    for name, table in tables:
        for ext, text in (("md", table.to_markdown()), ("tex", table.to_latex())):
            path = out_dir / f"{name}.{ext}"
            path.write_text(text, encoding="utf-8")
            written.append(path)
    return written


#: (module, with it, without it): the paired comparisons that isolate each module.
MODULE_PAIRS = (
    ("TeRM", "term", "baseline"),
    ("TeRM", "full", "tslc"),
    ("TSLC", "tslc", "baseline"),
    ("TSLC", "full", "term"),
)


def _groups(module: str, with_lines, by_key) -> list[tuple[str, set]]:
    """Episode subsets where a module should matter: loops for TSLC, distractors for TeRM."""
    keys = set(by_key)
    if module == "TSLC":
        loop = {line_key(ln) for ln in with_lines if ln["loop_detections"] > 0} & keys
        return [("loop detected (with TSLC)", loop), ("no loop detected", keys - loop)]
    dis = {k for k in keys if by_key[k]["distractors"] > 0}
    return [("same-category distractors", dis), ("no distractor", keys - dis)]


def module_effects(runs: dict[str, list], n_resamples: int = 10_000, seed: int = 0) -> Table:
    """Where each module helps or hurts: paired SR / SPL differences on episode subsets.

    TSLC's subsets split episodes by whether the run *with* TSLC detected a loop; TeRM's by
    whether the goal's house holds other objects of its category (``distractors`` > 0).
    Differences are paired by episode, in percent points, with 95% bootstrap intervals.

    Introduced in notebook 05.
    """
    cols = ["Module", "Comparison", "Episodes", "N", "ΔSR@1.0m", "ΔSPL@1.0m"]
    rows = []
    for module, a, b in MODULE_PAIRS:
        if a not in runs or b not in runs:
            continue
        by_b = {line_key(ln): ln for ln in runs[b]}
        by_a = {line_key(ln): ln for ln in runs[a] if line_key(ln) in by_b}
        for name, subset in _groups(module, list(by_a.values()), by_a):
            la = [ln for k, ln in by_a.items() if k in subset]
            if not la:
                rows.append([module, f"{a} − {b}", name, "0", "–", "–"])
                continue
            dsr = paired_difference(la, runs[b], "success_1m", n_resamples=n_resamples, seed=seed)
            dspl = paired_difference(la, runs[b], "spl_1m", n_resamples=n_resamples, seed=seed)
            rows.append([module, f"{a} − {b}", name, str(len(la)), _signed(dsr), _signed(dspl)])
    notes = [
        "Paired differences (percent points) on the same episodes, 95% percentile-bootstrap"
        f" intervals ({n_resamples} resamples, seed {seed}). Subsets are chosen by a rule fixed"
        " before looking at outcomes: loop detections of the run with TSLC, and whether other"
        " objects of the goal's category stand in its house."
    ]
    return Table(cols, rows, "Where TeRM and TSLC help or hurt (kit runs only)", notes,
                 align="lllrrr")  # fmt: skip
