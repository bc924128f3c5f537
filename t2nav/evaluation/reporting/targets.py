"""The targets of the stops (issue 19), checked on a run's lines: met or not, with the numbers.

The targets were set on train (where thresholds may be tuned); this module checks them on
whatever run it is given and its table names that run's split (the shipped one: val, where
nothing may be tuned):

- **verified share**: verified stops make >= 70% of the successes (1.0 m), per perception and
  configuration;
- **verified precision**: >= 0.9 of the verified stops succeed, per perception and
  configuration;
- **oracle >= learned**: the oracle's SR and SPL (1.0 m) are at least the learned detector's
  in every configuration (needs both perceptions).

A target whose denominator is 0 is ``not met`` (nothing supports it). This module reports;
it tunes nothing.

Introduced in notebook 06.
"""

from __future__ import annotations

from t2nav.evaluation.reporting.provenance_caption import provenance_of
from t2nav.evaluation.reporting.stops_loops import stop_scores
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import CONFIGS, by_perception

__all__ = ["MIN_PRECISION", "MIN_VERIFIED_SHARE", "target_rows", "targets"]

MIN_VERIFIED_SHARE = 0.70  # design (issue 19): verified stops' share of successes
MIN_PRECISION = 0.90  # design (issue 19): successes among verified stops


def _at_least(num: int, den: int, goal: float) -> tuple[str, bool]:
    if den == 0:
        return f"– (0/{den})", False
    return f"{num / den:.2f} ({num}/{den})", num / den >= goal


def _mean_pct(lines, field: str) -> float:
    return 100.0 * sum(float(ln[field]) for ln in lines) / len(lines)


def target_rows(runs: dict) -> list[dict]:
    """Every target check of ``runs`` ({perception: {config: lines}} or one run's
    {config: lines}) as dicts: ``target``, ``perception``, ``config``, ``value`` (text),
    ``goal`` (text) and ``met`` (bool).

    Introduced in notebook 06.
    """
    per = by_perception(runs)
    out = []
    for perception, p_runs in per.items():
        for cfg in CONFIGS:
            lines = p_runs.get(cfg)
            if not lines:
                continue
            sc = stop_scores(lines)
            share = _at_least(sc["verified_ok"], sc["successes"], MIN_VERIFIED_SHARE)
            prec = _at_least(sc["verified_ok"], sc["verified"], MIN_PRECISION)
            for name, (value, met), goal in (
                ("verified stops / successes", share, f">= {MIN_VERIFIED_SHARE:.2f}"),
                ("verified precision", prec, f">= {MIN_PRECISION:.2f}"),
            ):
                row = {"target": name, "perception": perception, "config": cfg}
                out.append({**row, "value": value, "goal": goal, "met": met})
    if {"oracle", "learned"} <= set(per):
        for cfg in CONFIGS:
            o, le = per["oracle"].get(cfg), per["learned"].get(cfg)
            if not o or not le:
                continue
            for field, label in (("success_1m", "SR"), ("spl_1m", "SPL")):
                a, b = _mean_pct(o, field), _mean_pct(le, field)
                out.append(
                    {
                        "target": f"oracle >= learned, {label}",
                        "perception": "both",
                        "config": cfg,
                        "value": f"{a:.1f} vs {b:.1f}",
                        "goal": "oracle >= learned",
                        "met": a >= b,
                    }
                )
    return out


def _splits(runs: dict) -> str:
    said = set()
    for p_runs in by_perception(runs).values():
        for cfg in CONFIGS:
            said |= {str(ln.get("split", "?")) for ln in p_runs.get(cfg, ())}
    return ", ".join(sorted(said)) or "no split"


def targets(runs: dict) -> Table:
    """The target checks of ``runs`` as a table (:func:`target_rows`).

    Introduced in notebook 06.
    """
    cols = ["Target", "Perception", "Configuration", "Value", "Goal", "Met"]
    rows = [
        [r["target"], r["perception"], r["config"], r["value"], r["goal"]]
        + ["met" if r["met"] else "not met"]
        for r in target_rows(runs)
    ]
    notes = [
        "Successes within 1.0 m. Verified stops / successes = successful verified stops /"
        " all successes; verified precision = successful verified stops / verified stops;"
        " oracle >= learned compares SR and SPL (percent) of the same configuration.",
        f"Values measured on {_splits(runs)}, the split of these lines. Thresholds are"
        " calibrated on train only (issue 19); on val the targets are reported, never tuned"
        " toward. A target with a zero denominator is not met.",
    ]
    caption = "Targets of the stops"
    prov = provenance_of(runs, CONFIGS)
    return Table(cols, rows, caption, notes, align="llllll", provenance=prov)
