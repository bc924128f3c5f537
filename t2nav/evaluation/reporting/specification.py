"""The specification table and curve: every reading and response of a study against its baseline.

A study (:mod:`t2nav.evaluation.runs.study`) holds one baseline per explorer and perception
and one file per reading, response or combination. Each file that is not a baseline becomes
one row: its module (TeRM, TSLC or both), reading or response and detection mode, all read from
its resolved YAML; its episodes and houses; SR and SPL at 1.0 m; and ΔSR, ΔSPL paired episode by
episode against the baseline of the same explorer and perception, with 95% house-clustered
percentile-bootstrap intervals
(:func:`~t2nav.evaluation.reporting.stats.clustered_difference`). A file must hold exactly the
baseline's episodes. The readings the train selection chose are marked ✓ (a mapping of dotted
agent fields, :func:`~t2nav.evaluation.runs.study.load_selection`), so a reader sees where the
chosen ones fall among all the choices the paper leaves open.

:func:`specification_table` gives the :class:`~t2nav.evaluation.reporting.table_format.Table`
(Markdown, LaTeX, JSON), :func:`specification_csv` the same rows as numbers, and
:func:`specification_curve` the effects sorted with their intervals (a figure for notebooks).

Introduced in notebook 08.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from t2nav.evaluation.reporting.provenance_caption import Interval, provenance_of
from t2nav.evaluation.reporting.stats import ClusteredDifference, clustered_difference
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.lines import line_key
from t2nav.evaluation.runs.study import StudyFile, baseline_of, load_study

__all__ = [
    "SpecRow",
    "specification_csv",
    "specification_curve",
    "specification_rows",
    "specification_table",
]

#: Order of the modules within a block, and their colours in the curve.
MODULE_ORDER = ("TeRM", "TSLC", "both", "kit rule")
MODULE_COLORS = {
    "TeRM": "tab:green",
    "TSLC": "tab:purple",
    "both": "tab:blue",
    "kit rule": "tab:gray",
}


@dataclass(frozen=True)
class SpecRow:
    """One row of the specification table.

    Attributes
    ----------
    file, baseline : the :class:`~t2nav.evaluation.runs.study.StudyFile` and its baseline
    n, houses : int, episodes and houses
    sr, spl : float, percent at 1.0 m
    d_sr, d_spl : :class:`~t2nav.evaluation.reporting.stats.ClusteredDifference`, percent
        points against the baseline
    chosen : bool, the train selection chose this file's readings

    Introduced in notebook 08.
    """

    file: StudyFile
    baseline: StudyFile
    n: int
    houses: int
    sr: float
    spl: float
    d_sr: ClusteredDifference
    d_spl: ClusteredDifference
    chosen: bool


def check_same_episodes(f: StudyFile, base: StudyFile) -> None:
    """Raise ValueError naming both files unless they hold the same episodes.

    Introduced in notebook 08.
    """
    a = {line_key(ln) for ln in f.lines}
    b = {line_key(ln) for ln in base.lines}
    if a != b:
        only_a, only_b = sorted(a - b), sorted(b - a)
        example = (only_a or only_b)[0]
        raise ValueError(
            f"{f.path} and its baseline {base.path} hold different episodes"
            f" ({len(only_a)} only in the first, {len(only_b)} only in the baseline,"
            f" e.g. {example!r}); a paired Δ needs the same episodes"
        )


def percent(lines: Sequence[dict[str, Any]], field: str) -> float:
    """Mean of ``field`` over ``lines`` in percent. Introduced in notebook 08."""
    return 100.0 * sum(float(ln[field]) for ln in lines) / len(lines)


def _as_files(study: str | Path | Sequence[StudyFile]) -> list[StudyFile]:
    return load_study(study) if isinstance(study, (str, Path)) else list(study)


def specification_rows(
    study: str | Path | Sequence[StudyFile],
    selection: Mapping[str, Any] | None = None,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> list[SpecRow]:
    """One :class:`SpecRow` per file that is not a baseline, in table order.

    Parameters
    ----------
    study : a study root or its files (:func:`~t2nav.evaluation.runs.study.load_study`)
    selection : chosen values, dotted agent field -> value, or None (nothing marked)

    Raises
    ------
    ValueError
        A block without exactly one baseline, or a file whose episodes are not its baseline's.

    Introduced in notebook 08.
    """
    files = _as_files(study)
    rows = []
    blocks = list(dict.fromkeys((f.explorer, f.perception) for f in files))
    for explorer, perception in blocks:
        block = [f for f in files if (f.explorer, f.perception) == (explorer, perception)]
        base = baseline_of(block, explorer, perception)
        block = [f for f in block if f.module != "baseline"]
        block.sort(key=lambda f: (MODULE_ORDER.index(f.module), f.reading, f.detection, f.name))
        for f in block:
            check_same_episodes(f, base)
            d_sr, d_spl = (
                clustered_difference(f.lines, base.lines, k, 0.95, n_resamples, seed)
                for k in ("success_1m", "spl_1m")
            )
            chosen = selection is not None and f.matches(selection)
            n_houses = len({ln["scene_id"] for ln in f.lines})
            sr, spl = percent(f.lines, "success_1m"), percent(f.lines, "spl_1m")
            rows.append(SpecRow(f, base, len(f.lines), n_houses, sr, spl, d_sr, d_spl, chosen))
    return rows


def study_runs(files: Sequence[StudyFile]) -> dict[str, dict[str, list]]:
    """``{perception: {"<explorer>/<name>": lines}}``, the form the provenance caption reads.

    Introduced in notebook 08.
    """
    out: dict[str, dict[str, list]] = {}
    for f in files:
        out.setdefault(f.perception, {})[f"{f.explorer}/{f.name}"] = f.lines
    return out


def run_names(files: Sequence[StudyFile]) -> list[str]:
    """The ``"<explorer>/<name>"`` keys of :func:`study_runs`, in the order of ``files``.

    Introduced in notebook 08.
    """
    return list(dict.fromkeys(f"{f.explorer}/{f.name}" for f in files))


def chosen_values(selection: Mapping[str, Any]) -> str:
    """The chosen values as ``"field = value, ..."``, sorted. Introduced in notebook 08."""
    return ", ".join(f"{k} = {v}" for k, v in sorted(selection.items()))


def selection_note(selection: Mapping[str, Any] | None) -> str:
    """What the chosen mark means, naming the chosen values. Introduced in notebook 08."""
    if selection is None:
        return "No train selection record given: no row is marked chosen."
    said = chosen_values(selection)
    return (
        f"✓: the readings chosen on train ({said}); a row is marked when its file runs every"
        " chosen value of its modules."
    )


def specification_table(
    study: str | Path | Sequence[StudyFile],
    selection: Mapping[str, Any] | None = None,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> Table:
    """The specification table of a study (see the module docstring).

    Parameters
    ----------
    study : a study root or its files
    selection : chosen values (dotted agent field -> value) or None

    Introduced in notebook 08.
    """
    files = _as_files(study)
    spec = specification_rows(files, selection, n_resamples, seed)
    cols = ["Explorer", "Perception", "File", "Module", "Reading / response", "Detection"]
    cols += ["N", "Houses", "SR", "SPL", "ΔSR", "ΔSPL", "Chosen"]
    rows, midrules, blocks = [], [], []
    for r in spec:
        f = r.file
        if (f.explorer, f.perception) not in blocks:
            blocks.append((f.explorer, f.perception))
            midrules.append(len(rows))
        rows.append(
            [f.explorer, f.perception, f.name, f.module, f.reading, f.detection]
            + [str(r.n), str(r.houses), f"{r.sr:.1f}", f"{r.spl:.1f}"]
            + [r.d_sr.houses.signed(), r.d_spl.houses.signed(), "✓" if r.chosen else ""]
        )
    bases = {(r.baseline.explorer, r.baseline.perception): r.baseline for r in spec}
    said = "; ".join(
        f"{e} / {p} ({b.name}): N {len(b.lines)}, SR {percent(b.lines, 'success_1m'):.1f},"
        f" SPL {percent(b.lines, 'spl_1m'):.1f}"
        for (e, p), b in bases.items()
    )
    notes = [
        "Each row is one result file; its module, reading or response and detection mode are"
        " read from its resolved configuration (<name>.config.yaml; a field it lacks at its"
        " value before that field existed), not from its name. SR / SPL: success within 1.0 m,"
        " percent. ΔSR / ΔSPL: percent points, paired episode by episode against the baseline"
        " of the same explorer and perception, on the same episodes, with a 95%"
        f" house-clustered percentile-bootstrap interval ({n_resamples} resamples, seed {seed};"
        " whole houses resampled with their episodes and pairing).",
        f"Baselines: {said or 'none'}.",
        selection_note(selection),
    ]
    caption = "Specification table: every reading and response against its explorer's baseline"
    files_read = []  # each block's baseline, then its rows
    for r in spec:
        files_read += [f for f in (r.baseline, r.file) if f not in files_read]
    interval = Interval("Δ", "houses", n_resamples, seed)
    prov = provenance_of(study_runs(files_read), run_names(files_read), (interval,))
    align = "llllll" + "r" * 6 + "c"
    return Table(cols, rows, caption, notes, midrules, align, True, prov)


def specification_csv(rows: Sequence[SpecRow]) -> str:
    """The rows as CSV numbers (percent; Δ with its house-clustered interval), one per file.

    Introduced in notebook 08.
    """
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    head = ["explorer", "perception", "file", "module", "reading", "detection", "n", "houses"]
    head += ["sr", "spl", "d_sr", "d_sr_low", "d_sr_high", "d_spl", "d_spl_low", "d_spl_high"]
    w.writerow(head + ["baseline", "chosen"])
    for r in rows:
        f, ds, dp = r.file, r.d_sr.houses, r.d_spl.houses
        nums = (r.sr, r.spl, ds.mean, ds.low, ds.high, dp.mean, dp.low, dp.high)
        w.writerow(
            [f.explorer, f.perception, f.name, f.module, f.reading, f.detection, r.n, r.houses]
            + [f"{x:.4f}" for x in nums]
            + [r.baseline.name, int(r.chosen)]
        )
    return out.getvalue()


def specification_curve(rows: Sequence[SpecRow], ax=None, metric: str = "sr"):
    """The effects sorted, each with its 95% house-clustered interval: one marker per row,
    coloured by module, the chosen readings drawn as stars.

    Parameters
    ----------
    rows : :func:`specification_rows`
    ax : matplotlib axes, or None for a new figure
    metric : ``"sr"`` or ``"spl"``

    Returns
    -------
    the axes (x: Δ in percent points; y: one row per file, smallest effect at the bottom)

    Introduced in notebook 08.
    """
    if metric not in ("sr", "spl"):
        raise ValueError(f"metric must be 'sr' or 'spl', got {metric!r}")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    if ax is None:
        ax = plt.subplots(figsize=(7.0, 0.3 * len(rows) + 1.5))[1]
    est = [(r, (r.d_sr if metric == "sr" else r.d_spl).houses) for r in rows]
    est.sort(key=lambda t: (t[1].mean, t[0].file.explorer, t[0].file.name))
    for y, (r, e) in enumerate(est):
        colour = MODULE_COLORS[r.file.module]
        err = [[e.mean - e.low], [e.high - e.mean]]
        ax.errorbar(e.mean, y, xerr=err, color=colour, capsize=2, lw=1)
        marker, size = ("*", 14) if r.chosen else ("o", 6)
        ax.plot(e.mean, y, marker, color=colour, ms=size, mec="black" if r.chosen else colour)
    labels = [f"{r.file.explorer}/{r.file.perception} {r.file.name}" for r, _ in est]
    ax.set_yticks(range(len(est)))
    ax.set_yticklabels(labels, fontsize=8)
    ax.axvline(0.0, color="grey", lw=0.8, ls="--")
    name = "ΔSR" if metric == "sr" else "ΔSPL"
    ax.set_xlabel(f"{name} against the explorer's baseline (pp, 95% house-clustered)")
    handles = [
        Line2D([], [], color=c, marker="o", ls="", label=m) for m, c in MODULE_COLORS.items()
    ]
    handles.append(Line2D([], [], color="black", marker="*", ls="", ms=10, label="chosen on train"))
    ax.legend(handles=handles, fontsize=8, loc="lower right")
    return ax
