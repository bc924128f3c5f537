"""Why episodes fail, per configuration, and which failures each module fixes or creates.

- **``failures``** (:func:`failures_table`): per perception and configuration, the episodes of
  each class of :mod:`t2nav.evaluation.metrics.failures` (the result line's ``failure``), as
  counts and percent of the configuration's episodes.
- **``failure_transitions``** (:func:`transitions_table`): per perception and module, the
  baseline's class against the class of the configuration with the module (+TeRM, +TSLC,
  full) on the same episode (:data:`TRANSITIONS`). Only episodes whose class changed are
  listed, with their count; "fixed" rows go from a failure to a success, "broken" ones the
  other way, "changed" ones from one failure (or success) class to another.
- :func:`plot_failure_breakdown`: stacked bars of the breakdown, one bar per configuration
  (notebook 07 draws it).

Introduced in notebook 07.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np

from t2nav.evaluation.metrics.failures import FAILURE_CLASSES, SUCCESSES
from t2nav.evaluation.reporting.provenance_caption import provenance_of
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import CONFIGS, by_perception
from t2nav.evaluation.runs.lines import line_key

__all__ = [
    "TRANSITIONS",
    "failure_counts",
    "failures_table",
    "plot_failure_breakdown",
    "transitions",
    "transitions_table",
]

#: (module label, configuration with it): each is compared with the baseline, episode by episode.
TRANSITIONS = (("+TeRM", "term"), ("+TSLC", "tslc"), ("full", "full"))

#: One colour per class for the stacked bars: successes green, failures by kind.
CLASS_COLORS = {
    "verified": "#1a9850",
    "final_guess": "#91cf60",
    "stopped_at_lookalike": "#d73027",
    "stopped_at_other_instance": "#f46d43",
    "stopped_near": "#fdae61",
    "targeted_rejected": "#a50026",
    "budget_spent_seen": "#4575b4",
    "budget_spent_unseen": "#91bfdb",
    "never_seen": "#762a83",
    "seen_not_targeted": "#c2a5cf",
    "stopped_elsewhere": "#878787",
}


def failure_counts(lines: Sequence[dict[str, Any]]) -> dict[str, int]:
    """``{class: episodes}`` for every class of :data:`FAILURE_CLASSES` (zeros included).

    Raises
    ------
    ValueError
        If a line's ``failure`` is not a known class (names the episode and the value).

    Introduced in notebook 07.
    """
    out = {c: 0 for c in FAILURE_CLASSES}
    for ln in lines:
        c = ln.get("failure")
        if c not in out:
            raise ValueError(f"line {line_key(ln)}: field 'failure' is {c!r}, not a known class")
        out[c] += 1
    return out


def failures_table(runs: dict) -> Table:
    """Counts and percent of each class per perception and configuration.

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}

    Introduced in notebook 07.
    """
    cols = ["Perception", "Configuration", "N", *FAILURE_CLASSES]
    rows = []
    for perception, p_runs in by_perception(runs).items():
        for cfg in CONFIGS:
            lines = p_runs.get(cfg)
            if not lines:
                continue
            n = len(lines)
            counts = failure_counts(lines)
            cells = [f"{counts[c]} ({100.0 * counts[c] / n:.1f}%)" for c in FAILURE_CLASSES]
            rows.append([perception, cfg, str(n), *cells])
    notes = [
        "Each episode's class from world truth the agent never sees"
        " (t2nav.evaluation.metrics.failures, in order of precedence): successes verified and"
        " final_guess (STOP within 1.0 m); stopped_at_lookalike / stopped_at_other_instance"
        " (STOP within 2.0 m of the footprint of a twin / another same-category instance, the"
        " nearest instance); stopped_near (STOP within 2.0 m of a goal view point);"
        " targeted_rejected (the agent reached and targeted the goal, then dropped it);"
        " budget_spent_seen / _unseen (no STOP); never_seen, seen_not_targeted,"
        " stopped_elsewhere (other STOPs, by how far the agent got with the goal).",
        "Seen: the goal covered at least 0.5% of an agent frame (an id pass only the scorer"
        " reads); targeted: a target node within 0.5 m of the goal's footprint.",
    ]
    align = "ll" + "r" * (len(cols) - 2)
    caption = "Why episodes fail: class counts (% of N)"
    prov = provenance_of(runs, CONFIGS)
    return Table(cols, rows, caption, notes, align=align, wide=True, provenance=prov)


def transitions(base_lines, other_lines) -> Counter:
    """``Counter`` of (baseline class, other class) over the episodes both ran.

    Introduced in notebook 07.
    """
    base = {line_key(ln): ln["failure"] for ln in base_lines}
    return Counter(
        (base[line_key(ln)], ln["failure"]) for ln in other_lines if line_key(ln) in base
    )


def _kind(a: str, b: str) -> str:
    if a not in SUCCESSES and b in SUCCESSES:
        return "fixed"
    if a in SUCCESSES and b not in SUCCESSES:
        return "broken"
    return "changed"


def transitions_table(runs: dict) -> Table:
    """Per perception and module: baseline class -> class with the module, changed episodes.

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}

    Introduced in notebook 07.
    """
    cols = ["Perception", "Module", "Baseline class", "Class with module", "Kind", "Episodes"]
    rows, summary = [], []
    order = {c: i for i, c in enumerate(FAILURE_CLASSES)}
    for perception, p_runs in by_perception(runs).items():
        base = p_runs.get("baseline")
        if not base:
            continue
        for label, cfg in TRANSITIONS:
            if cfg not in p_runs:
                continue
            moves = transitions(base, p_runs[cfg])
            same = sum(k for (a, b), k in moves.items() if a == b)
            changed = sorted(
                ((a, b) for a, b in moves if a != b),
                key=lambda ab: (-moves[ab], order[ab[0]], order[ab[1]]),
            )
            for a, b in changed:
                rows.append([perception, label, a, b, _kind(a, b), str(moves[(a, b)])])
            kinds = Counter()
            for a, b in changed:
                kinds[_kind(a, b)] += moves[(a, b)]
            summary.append(
                f"{perception} {label}: {sum(moves.values())} paired episodes, {same} same class,"
                f" {kinds['fixed']} fixed, {kinds['broken']} broken, {kinds['changed']} changed"
            )
    notes = [
        "Episode by episode on the same episodes: the baseline's class (result line 'failure')"
        " against the class of the configuration with the module; rows list only episodes whose"
        " class changed. fixed = failure to success, broken = success to failure.",
    ]
    if summary:
        notes.append("; ".join(summary) + ".")
    caption = "Which failures each module fixes and creates (baseline class -> with module)"
    prov = provenance_of(runs, ("baseline", *(cfg for _, cfg in TRANSITIONS)))
    return Table(cols, rows, caption, notes, align="llllcr", provenance=prov)


def plot_failure_breakdown(runs: dict, perception: str | None = None, ax=None):
    """Stacked bars of the class shares (%) per configuration, one bar each.

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}
    perception : str, which perception to draw (None: the first present)
    ax : matplotlib axes (None: a new figure)

    Returns
    -------
    The axes.

    Introduced in notebook 07.
    """
    import matplotlib.pyplot as plt

    per = by_perception(runs)
    if not per:
        raise ValueError("runs holds no result lines")
    p = perception if perception is not None else next(iter(per))
    if p not in per:
        raise ValueError(f"perception {p!r} not in the runs ({sorted(per)})")
    cfgs = [c for c in CONFIGS if per[p].get(c)]
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    x = np.arange(len(cfgs))
    bottom = np.zeros(len(cfgs))
    for cls in FAILURE_CLASSES:
        share = np.array(
            [100.0 * failure_counts(per[p][c])[cls] / len(per[p][c]) for c in cfgs], dtype=float
        )
        if not share.any():
            continue
        ax.bar(x, share, bottom=bottom, color=CLASS_COLORS[cls], label=cls, width=0.6)
        bottom += share
    ax.set_xticks(x, cfgs)
    ax.set_ylabel("episodes (%)")
    ax.set_ylim(0, 100)
    ax.set_title(f"Why episodes end as they do ({p} perception)")
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize="small")
    return ax
