"""Redundant exploration per configuration: the ``redundancy`` table and the coverage curves.

The fields are the result lines' (schema 5, :mod:`t2nav.evaluation.metrics.redundancy`):

- **Table** (:func:`redundancy_table`): one row per result file (perception, configuration),
  the mean of each field with a 95% house-clustered percentile-bootstrap interval
  (:func:`~t2nav.evaluation.reporting.stats.cluster_bootstrap_ci`: whole houses resampled),
  and the paired Δ to the baseline file of the same perception, on the episodes both ran,
  with the same kind of interval. A mean is taken over the episodes where the field is
  defined (``new_area_per_m`` needs a path, ``revisit_steps_exploring`` the agent's modes). A
  run whose lines predate the fields (schema 4) gets "–" cells and a note names it.
- **Coverage curves** (:func:`coverage_curves`, numbers from :func:`mean_coverage`): the mean
  known area of the agent's map against steps, with a house-clustered 95% band; an episode
  that ended keeps its final area.

Introduced in notebook 08.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from t2nav.evaluation.metrics.redundancy import (
    AREA_STEPS,
    CELL_M,
    COVERAGE_EVERY_STEPS,
    GAP_STEPS,
)
from t2nav.evaluation.reporting.provenance_caption import Interval, provenance_of
from t2nav.evaluation.reporting.stats import cluster_bootstrap_ci
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.files import read_results
from t2nav.evaluation.runs.folders import RUN_CONFIGS, by_perception
from t2nav.evaluation.runs.lines import line_key

__all__ = ["QUANTITIES", "coverage_curves", "has_redundancy", "mean_coverage", "redundancy_table"]

#: (label, field, key in the field or None, scale, decimals) of each column pair of the table.
QUANTITIES = (
    ("Redundant steps %", "redundant_share_30", None, 100.0, 1),
    ("Revisit steps (exploring)", "revisit_steps_exploring", None, 1.0, 1),
    *((f"Area@{n} m²", "area_seen_m2_at", str(n), 1.0, 1) for n in AREA_STEPS),
    ("New area m²/m", "new_area_per_m", None, 1.0, 2),
)


def has_redundancy(runs: dict) -> bool:
    """Whether any line of ``runs`` ({perception: {config: lines}}) carries the fields.

    Introduced in notebook 08.
    """
    per = by_perception(runs)
    return any("redundant_share_30" in ln for r in per.values() for c in r.values() for ln in c)


def _value(line: dict[str, Any], field: str, key: str | None, scale: float) -> float | None:
    v = line.get(field)
    if key is not None and v is not None:
        v = v.get(key)
    return None if v is None else float(v) * scale


def _cell(values, houses, digits: int, n_resamples: int, seed: int, signed: bool) -> str:
    if not values:
        return "–"
    lo, hi = cluster_bootstrap_ci(values, houses, 0.95, n_resamples, seed)
    f = f"+.{digits}f" if signed else f".{digits}f"
    return f"{float(np.mean(values)):{f}} [{lo:{f}}, {hi:{f}}]"


def _mean_cell(lines, q, n_resamples: int, seed: int) -> str:
    _, field, key, scale, digits = q
    pairs = [(_value(ln, field, key, scale), str(ln["scene_id"])) for ln in lines]
    pairs = [(v, h) for v, h in pairs if v is not None]
    return _cell([v for v, _ in pairs], [h for _, h in pairs], digits, n_resamples, seed, False)


def _delta_cell(lines, base, q, n_resamples: int, seed: int) -> str:
    _, field, key, scale, digits = q
    by_b = {line_key(ln): ln for ln in base}
    d, houses = [], []
    for ln in lines:
        other = by_b.get(line_key(ln))
        if other is None:
            continue
        a, b = _value(ln, field, key, scale), _value(other, field, key, scale)
        if a is not None and b is not None:
            d.append(a - b)
            houses.append(str(ln["scene_id"]))
    return _cell(d, houses, digits, n_resamples, seed, True)


def _ordered(p_runs: dict) -> list[str]:
    known = [c for c in RUN_CONFIGS if c in p_runs]
    return known + sorted(c for c in p_runs if c not in known)


def redundancy_table(runs: dict, n_resamples: int = 10_000, seed: int = 0) -> Table:
    """The ``redundancy`` table: each field's mean per result file and its Δ to the baseline.

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}

    Introduced in notebook 08.
    """
    cols = ["Perception", "Configuration", "N", "Houses"]
    for label, *_ in QUANTITIES:
        cols += [label, f"Δ {label}"]
    rows, stale = [], []
    for perception, p_runs in by_perception(runs).items():
        base = p_runs.get("baseline")
        base_ok = base is not None and all("redundant_share_30" in ln for ln in base)
        for cfg in _ordered(p_runs):
            lines = p_runs[cfg]
            houses = str(len({ln["scene_id"] for ln in lines}))
            row = [perception, cfg, str(len(lines)), houses]
            if not all("redundant_share_30" in ln for ln in lines):
                stale.append(f"{perception}/{cfg}")
                rows.append(row + ["–"] * (2 * len(QUANTITIES)))
                continue
            for q in QUANTITIES:
                row.append(_mean_cell(lines, q, n_resamples, seed))
                paired = base_ok and cfg != "baseline"
                row.append(_delta_cell(lines, base, q, n_resamples, seed) if paired else "–")
            rows.append(row)
    notes = [
        f"Redundant steps: share of steps spent in a {CELL_M:g} m ground-plane cell (world x, z)"
        f" that the agent occupied at least {GAP_STEPS} steps earlier, from the world positions"
        " (a stay of that long in one cell counts too); revisit steps (exploring): such steps"
        " made while exploring, per episode.",
        "Area@n: the area the agent's own occupancy map knows (cells not unknown) after n"
        " steps; an episode that ended earlier keeps its final area. New area m²/m: the final"
        " known area over the path length. The map is read every"
        f" {COVERAGE_EVERY_STEPS} steps and never changes an action.",
        "Means over the episodes where a field is defined, with 95% house-clustered"
        f" percentile-bootstrap intervals ({n_resamples} resamples, seed {seed}); Δ is the"
        " paired difference to the baseline of the same perception on the episodes both ran,"
        " its interval resampling houses too.",
    ]
    if stale:
        notes.append(
            "– : the lines of " + ", ".join(stale) + " predate the redundancy fields (result"
            " schema 4); rerun them to fill these cells."
        )
    intervals = (
        Interval("means", "houses", n_resamples, seed),
        Interval("Δ", "houses", n_resamples, seed),
    )
    prov = provenance_of(runs, None, intervals)
    caption = "Redundant exploration and the area the agent's map knows, per configuration"
    align = "ll" + "r" * (len(cols) - 2)
    return Table(cols, rows, caption, notes, align=align, wide=True, provenance=prov)


def _as_lines(source) -> list[dict[str, Any]]:
    if isinstance(source, (str, Path)):
        return read_results(source)
    return list(source)


def _label(lines: Sequence[dict[str, Any]]) -> str:
    names = sorted({f"{ln.get('perception', '?')} {ln.get('config', '?')}" for ln in lines})
    return ", ".join(names)


def mean_coverage(lines: Sequence[dict[str, Any]], n_resamples: int = 2_000, seed: int = 0):
    """Mean known area against steps over ``lines``, with a house-clustered 95% band.

    Each episode's ``coverage_curve_m2`` is read at steps 10, 20, ...; past its end it keeps
    its last entry, the final area.

    Returns
    -------
    steps : (S,) int, 10, 20, ..., up to the longest curve
    mean, low, high : (S,) float, m²

    Raises
    ------
    ValueError
        If ``lines`` is empty or a line has no ``coverage_curve_m2`` (schema 4, or an agent
        without a map): names the episode.

    Introduced in notebook 08.
    """
    if not lines:
        raise ValueError("lines is empty: no coverage curves")
    curves, houses = [], []
    for ln in lines:
        c = ln.get("coverage_curve_m2")
        if not c:
            raise ValueError(f"line {line_key(ln)}: field 'coverage_curve_m2' is {c!r}")
        curves.append([float(a) for a in c])
        houses.append(str(ln["scene_id"]))
    n = max(len(c) for c in curves)
    grid = np.array([c + [c[-1]] * (n - len(c)) for c in curves])  # (E, S) m²
    bands = [cluster_bootstrap_ci(grid[:, j], houses, 0.95, n_resamples, seed) for j in range(n)]
    steps = COVERAGE_EVERY_STEPS * np.arange(1, n + 1)
    lo, hi = np.array(bands).reshape(-1, 2).T
    return steps, grid.mean(axis=0), lo, hi


def coverage_curves(files_or_lines, ax=None, n_resamples: int = 2_000, seed: int = 0):
    """Plot the mean known area against steps with its band, one curve per source.

    Parameters
    ----------
    files_or_lines : a result file, a list of result lines (one curve), a list of files, or
        a dict {label: file or lines}
    ax : matplotlib axes, optional (default: a new figure)

    Returns
    -------
    the axes

    Introduced in notebook 08.
    """
    if isinstance(files_or_lines, dict):
        sources = [(str(k), _as_lines(v)) for k, v in files_or_lines.items()]
    elif isinstance(files_or_lines, (str, Path)):
        sources = [(None, _as_lines(files_or_lines))]
    else:
        items = list(files_or_lines)
        if items and all(isinstance(x, (str, Path)) for x in items):
            sources = [(None, _as_lines(x)) for x in items]
        else:
            sources = [(None, items)]
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.subplots(figsize=(6.0, 3.5))[1]
    for label, lines in sources:
        steps, mean, lo, hi = mean_coverage(lines, n_resamples, seed)
        (line,) = ax.plot(steps, mean, label=label or _label(lines))
        ax.fill_between(steps, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set_xlabel("steps")
    ax.set_ylabel("known area of the agent's map (m²)")
    ax.legend(loc="lower right", fontsize="small")
    return ax
