"""The headroom table: how much a perfect recognition or loop component could add at most.

``t2nav reproduce --headroom`` runs, under learned perception, the baseline and full T²-Nav
as they are and with each component oracle alone and both together
(:data:`HEADROOM_CONFIGS`, named by their axes: ``full+rec_oracle``, ``baseline+loops_oracle``,
``full+rec_oracle+loops_oracle``, ...; :mod:`t2nav.agent.oracles`). :func:`headroom_table`
lists, per configuration, its axes (recognition, loops), N, SR and SPL at 1.0 m with 95%
bootstrap intervals over episodes, the paired ΔSR and ΔSPL to the same ablation without oracles
with intervals that resample houses, as Table II's (the episode-level one beside them), and,
for lines that carry a ``failure`` class, the failure breakdown.

How to read it: ``+rec_oracle`` minus the plain run is what recognition (telling the goal
from look-alikes, verifying it) costs; what stays missing under ``+rec_oracle+loops_oracle``
is exploration and stopping. ``+loops_oracle`` against the plain ``full`` separates TSLC's
detector (replaced by the truth) from its response (kept): if the response fed with true
revisits changes nothing either, the null result is the response's.

Introduced in notebook 07.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from t2nav.agent.config import config_name, parse_config_name
from t2nav.evaluation.reporting.provenance_caption import bootstrap_intervals, provenance_of
from t2nav.evaluation.reporting.stats import clustered_difference, summarize
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import load_runs

__all__ = ["HEADROOM_AXES", "HEADROOM_CONFIGS", "HEADROOM_PERCEPTION", "headroom_table"]

#: The ablations of the headroom runs.
HEADROOM_ABLATIONS = ("baseline", "full")

#: (recognition, loops) of each headroom run: as is, each oracle alone, both.
HEADROOM_AXES = (("detector", None), ("oracle", None), ("detector", "oracle"), ("oracle", "oracle"))

#: Every configuration of the headroom run, plain ones first (6 oracle runs + 2 plain).
HEADROOM_CONFIGS = tuple(
    config_name(a, r, lo) for a in HEADROOM_ABLATIONS for r, lo in HEADROOM_AXES
)

#: The headroom runs use the kit's own detector only (the oracle perception is its own axis).
HEADROOM_PERCEPTION = "learned"


def load_headroom(run_dir: str | Path) -> dict[str, list]:
    """``{config: lines}`` of the headroom configurations present in
    ``<run_dir>/learned/`` (or ``run_dir`` itself when it holds them flat).

    Introduced in notebook 07.
    """
    run_dir = Path(run_dir)
    nested = run_dir / HEADROOM_PERCEPTION
    return load_runs(nested if nested.is_dir() else run_dir, HEADROOM_CONFIGS)


def has_oracle_runs(runs: dict) -> bool:
    """Whether ``runs`` ({config: lines}) holds any oracle configuration.

    Introduced in notebook 07.
    """
    return any(parse_config_name(c)[1] for c in runs)


def failure_breakdown(lines: Sequence[dict[str, Any]]) -> str:
    """``"class n, ..."`` of the lines' ``failure`` field (most frequent first), or ``"–"``
    when the lines carry none.

    Introduced in notebook 07.
    """
    counts: dict[str, int] = {}
    for ln in lines:
        f = ln.get("failure")
        if f is not None:
            counts[str(f)] = counts.get(str(f), 0) + 1
    if not counts:
        return "–"
    return ", ".join(f"{k} {v}" for k, v in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def headroom_table(runs: dict, n_resamples: int = 10_000, seed: int = 0) -> Table:
    """The headroom table of ``runs`` ({config: lines} of one perception).

    Parameters
    ----------
    runs : {config: result lines}, the headroom configurations present
    n_resamples, seed : of the bootstrap intervals

    Raises
    ------
    ValueError
        A line whose ``recognition`` / ``loops`` disagree with its configuration's name.

    Introduced in notebook 07.
    """
    cols = ["Configuration", "Recognition", "Loops", "N", "SR", "SPL"]
    cols += ["ΔSR", "ΔSR ep.", "ΔSPL", "ΔSPL ep.", "Failures"]
    rows = []
    kw = {"n_resamples": n_resamples, "seed": seed}
    for cfg in HEADROOM_CONFIGS:
        lines = runs.get(cfg)
        if not lines:
            continue
        ablation, axes = parse_config_name(cfg)
        rec = axes.get("recognition", "detector")
        loops = axes.get("loops", "tslc" if ablation == "full" else "off")
        said = sorted({(str(ln.get("recognition")), str(ln.get("loops"))) for ln in lines})
        if said != [(rec, loops)]:
            raise ValueError(
                f"headroom: lines of {cfg!r} say (recognition, loops) {said}, "
                f"the name says {(rec, loops)}"
            )
        s = summarize(lines, **kw)
        base = runs.get(ablation) if cfg != ablation else None
        deltas = ["–"] * 4
        if base:
            deltas = []
            for field in ("success_1m", "spl_1m"):
                d = clustered_difference(lines, base, field, 0.95, n_resamples, seed)
                deltas += [d.houses.signed(), d.episodes.interval()]
        row = [cfg, rec, loops, str(s.n), s["success_1m"].fmt(1), s["spl_1m"].fmt(1)]
        rows.append(row + deltas + [failure_breakdown(lines)])
    notes = [
        "Learned perception throughout. recognition oracle: the matcher and the verifier are"
        " told which detection is the goal (the world's goal-instance mask matched to the"
        " detections by IoU >= 0.5; no id reaches any other part of the agent). loops oracle:"
        " TSLC's response (the blacklist) receives the ground-truth revisit events as they"
        " happen, in exploring mode only, instead of the detector's output.",
        "SR / SPL at 1.0 m in percent with 95% percentile-bootstrap intervals over episodes"
        f" ({n_resamples} resamples, seed {seed}); Δ is the paired difference to the same"
        " ablation without oracles, on the same episodes. Δ's interval resamples houses"
        " (scene_id), keeping each house's episodes and their pairing, as Table II's; 'ep.' is"
        " the episode-level interval of the same Δ. Failures: the lines' failure classes (–"
        " when the lines carry none).",
    ]
    caption = "Headroom: component oracles under learned perception (%)"
    prov = provenance_of(runs, HEADROOM_CONFIGS, bootstrap_intervals(n_resamples, seed))
    return Table(cols, rows, caption, notes, align="lllrrrrrrrl", wide=True, provenance=prov)
