"""Where each module helps or hurts: paired differences on the episodes it should matter for.

Each module is isolated by the two pairs of configurations that differ only in it
(:data:`MODULE_PAIRS`). Both modules are measured on two splits of the episodes, each fixed
before looking at outcomes:

- **look-alike** episodes (a same-category distractor with the goal's mesh and colour,
  ``lookalike`` of the episode) against the rest: where TeRM's identity keeping should matter;
- episodes with **true loops** against the rest: where the run *without* the module revisited
  a place (ground truth from the world positions, :mod:`t2nav.evaluation.metrics.loops`), i.e. where
  TSLC should get the agent out. The run without the module is used so that the split does
  not depend on what the module did.

One block of rows per perception; a note gives TSLC's loop-detection precision and recall
per configuration against the same ground truth
(:func:`t2nav.evaluation.reporting.stops_loops.loop_scores`).

Introduced in notebook 08.
"""

from __future__ import annotations

from t2nav.evaluation.reporting.provenance_caption import bootstrap_intervals, provenance_of
from t2nav.evaluation.reporting.stats import clustered_difference
from t2nav.evaluation.reporting.stops_loops import loop_scores
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import RUN_CONFIGS, by_perception
from t2nav.evaluation.runs.lines import line_key

#: (module, with it, without it): the paired comparisons that isolate each module.
MODULE_PAIRS = (
    ("TeRM", "term", "baseline"),
    ("TeRM", "full", "tslc"),
    ("TSLC", "tslc", "baseline"),
    ("TSLC", "full", "term"),
)


def episode_groups(without_lines) -> list[tuple[str, set]]:
    """The four subsets of episode keys: look-alike or not, true loops (without the module) or not.

    Introduced in notebook 08.
    """
    keys = {line_key(ln) for ln in without_lines}
    look = {line_key(ln) for ln in without_lines if ln["lookalike"]}
    loop = {line_key(ln) for ln in without_lines if ln["loop_true_events"] > 0}
    return [
        ("look-alike distractor", look),
        ("no look-alike", keys - look),
        ("true loop (run without)", loop),
        ("no true loop", keys - loop),
    ]


def module_effects(runs: dict, n_resamples: int = 10_000, seed: int = 0) -> Table:
    """Where each module helps or hurts: paired SR / SPL differences on episode subsets.

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}

    Differences are paired by episode, in percent points, with 95% bootstrap intervals that
    resample the subset's houses (:func:`~t2nav.evaluation.reporting.stats.clustered_difference`)
    and, beside them, the episode-level ones.

    Introduced in notebook 08.
    """
    cols = ["Perception", "Module", "Comparison", "Episodes", "N", "Houses"]
    cols += ["ΔSR@1.0m", "ΔSR ep.", "ΔSPL@1.0m", "ΔSPL ep."]
    rows = []
    for perception, p_runs in by_perception(runs).items():
        for module, a, b in MODULE_PAIRS:
            if a not in p_runs or b not in p_runs:
                continue
            by_b = {line_key(ln): ln for ln in p_runs[b]}
            by_a = {line_key(ln): ln for ln in p_runs[a] if line_key(ln) in by_b}
            for name, subset in episode_groups([by_b[k] for k in by_a]):
                la = [ln for k, ln in by_a.items() if k in subset]
                houses = str(len({ln["scene_id"] for ln in la}))
                head = [perception, module, f"{a} − {b}", name, str(len(la)), houses]
                if not la:
                    rows.append(head + ["–"] * 4)
                    continue
                for field in ("success_1m", "spl_1m"):
                    d = clustered_difference(la, p_runs[b], field, 0.95, n_resamples, seed)
                    head += [d.houses.signed(), d.episodes.interval()]
                rows.append(head)
    notes = [
        "Paired differences (percent points) on the same episodes, 95% percentile-bootstrap"
        f" intervals ({n_resamples} resamples, seed {seed}) that resample the subset's houses"
        " (keeping each house's episodes and pairing); 'ep.' resamples episodes. Subsets are"
        " fixed before looking at outcomes: whether the episode has a look-alike distractor"
        " (same category, mesh and colour as the goal), and whether the run without the"
        " module made a true loop (a return to within 1.0 m of a place visited at least 30"
        " steps earlier after being more than 2.0 m away, from the world positions)."
    ]
    pr = []
    for perception, p_runs in by_perception(runs).items():
        for cfg in ("tslc", "full"):
            if cfg in p_runs:
                sc = loop_scores(p_runs[cfg])
                p = "–" if sc["precision"] is None else f"{sc['precision']:.2f}"
                r = "–" if sc["recall"] is None else f"{sc['recall']:.2f}"
                pr.append(
                    f"{perception} {cfg}: precision {p} ({sc['detections_true']}/"
                    f"{sc['detections']}), recall {r} ({sc['events_detected']}/"
                    f"{sc['events']})"
                )
    if pr:
        notes.append("TSLC's loop detections against the true loops: " + "; ".join(pr) + ".")
    configs = sorted({c for _, a, b in MODULE_PAIRS for c in (a, b)}, key=RUN_CONFIGS.index)
    prov = provenance_of(runs, configs, bootstrap_intervals(n_resamples, seed, means=None))
    caption = "Where TeRM and TSLC help or hurt (kit runs only)"
    return Table(cols, rows, caption, notes, align="llllrrrrrr", provenance=prov)
