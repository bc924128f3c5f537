"""How runs ended and how their loop detections fared: counts per configuration.

- **Stop kinds** (``stop_kind`` of the result lines): ``verified`` (STOP after a passed
  verification), ``final_guess`` (STOP at the best candidate seen, no threshold), ``none``
  (the step budget ran out). Verified precision = successes (1.0 m) among the verified
  stops; verified recall = successful verified stops among the episodes whose agent came
  within 1.0 m of the goal's view points at some step (the line's ``goal_reached``; ``–`` for
  lines without it); the share of successes from final guesses = final-guess successes / all
  successes.
- **Loop detection** against the ground-truth revisits of :mod:`t2nav.evaluation.metrics.loops`,
  summed over the episodes of a configuration (``–`` when the denominator is 0 or the lines
  predate the field, ``– (no TSLC)`` for the configurations without TSLC). Primary (issue 18):
  precision = strictly true detections (an exploring revisit in the window within 1.0 m of
  the matched place) / detections, recall = strictly detected exploring events / exploring
  events. Lenient beside: precision = detections with any revisit in the window /
  detections, recall = detected true loop events / true loop events.

Introduced in notebook 06.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from t2nav.agent.config import APPENDIX
from t2nav.core.record import STOP_KINDS
from t2nav.evaluation.reporting.provenance_caption import provenance_of
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import RUN_CONFIGS, by_perception


def stop_counts(lines: Sequence[dict[str, Any]]) -> dict[str, int]:
    """``{stop kind: episodes}`` for every kind of :data:`t2nav.core.record.STOP_KINDS`.

    Introduced in notebook 06.
    """
    out = {k: 0 for k in STOP_KINDS}
    for ln in lines:
        out[str(ln["stop_kind"])] += 1
    return out


def stop_scores(lines: Sequence[dict[str, Any]]) -> dict[str, float | int | None]:
    """Verified precision and recall and the final guesses' share of successes (at 1.0 m).

    Returns
    -------
    dict with ``verified``, ``verified_ok``, ``successes``, ``guess_successes`` (ints),
    ``reached`` (int, None when a line has no ``goal_reached``) and ``precision``, ``recall``,
    ``guess_share`` (float in [0, 1] or None)

    Introduced in notebook 06.
    """
    verified = [ln for ln in lines if ln["stop_kind"] == "verified"]
    ok = sum(bool(ln["success_1m"]) for ln in verified)
    wins = sum(bool(ln["success_1m"]) for ln in lines)
    guess = sum(bool(ln["success_1m"]) for ln in lines if ln["stop_kind"] == "final_guess")
    flags = [ln.get("goal_reached") for ln in lines]
    reached = None if any(f is None for f in flags) else sum(bool(f) for f in flags)
    return {
        "verified": len(verified),
        "verified_ok": ok,
        "successes": wins,
        "guess_successes": guess,
        "reached": reached,
        "precision": ok / len(verified) if verified else None,
        "recall": ok / reached if reached else None,
        "guess_share": guess / wins if wins else None,
    }


def loop_scores(lines: Sequence[dict[str, Any]]) -> dict[str, float | int | None]:
    """Loop-detection counts, precision and recall summed over ``lines``.

    Returns
    -------
    dict with ``detections``, ``detections_true``, ``events``, ``events_detected``,
    ``episodes_with_loops`` (ints), ``precision`` and ``recall`` (lenient, float in [0, 1] or
    None), and the primary figures ``detections_true_strict``, ``events_exploring``,
    ``events_detected_exploring``, ``episodes_with_exploring_loops``, ``precision_strict``
    and ``recall_exploring`` (None when a line lacks the fields)

    Introduced in notebook 06.
    """
    det = sum(int(ln["loop_detections"]) for ln in lines)
    true = sum(int(ln["loop_detections_true"]) for ln in lines)
    events = sum(int(ln["loop_true_events"]) for ln in lines)
    found = sum(int(ln["loop_events_detected"]) for ln in lines)
    strict = _sum(lines, "loop_detections_true_strict")
    ex = _sum(lines, "loop_true_events_exploring")
    ex_found = _sum(lines, "loop_events_detected_exploring")
    return {
        "detections": det,
        "detections_true": true,
        "events": events,
        "events_detected": found,
        "episodes_with_loops": sum(int(ln["loop_true_events"]) > 0 for ln in lines),
        "precision": true / det if det else None,
        "recall": found / events if events else None,
        "detections_true_strict": strict,
        "events_exploring": ex,
        "events_detected_exploring": ex_found,
        "episodes_with_exploring_loops": None
        if ex is None
        else sum(int(ln["loop_true_events_exploring"]) > 0 for ln in lines),
        "precision_strict": strict / det if strict is not None and det else None,
        "recall_exploring": ex_found / ex if ex_found is not None and ex else None,
    }


def _sum(lines, field: str) -> int | None:
    """Sum of ``field`` over ``lines``; None when some line lacks it (or holds None)."""
    vals = [ln.get(field) for ln in lines]
    return None if any(v is None for v in vals) else sum(int(v) for v in vals)


def _mean_pct(lines, field: str) -> str:
    return f"{100.0 * sum(float(ln[field]) for ln in lines) / len(lines):.1f}"


def _ratio(num: int, den: int) -> str:
    return "–" if den == 0 else f"{num / den:.2f} ({num}/{den})"


def _primary(lp: dict, tslc: bool) -> list[str]:
    """The strict, exploring-mode precision and recall cells."""
    if not tslc:
        return ["– (no TSLC)", "– (no TSLC)"]
    strict, ex, found = (
        lp["detections_true_strict"],
        lp["events_exploring"],
        lp["events_detected_exploring"],
    )
    return [
        "–" if strict is None else _ratio(strict, lp["detections"]),
        "–" if ex is None or found is None else _ratio(found, ex),
    ]


def stops_and_loops(runs: dict) -> Table:
    """Per perception and configuration: stop kinds, SR / SPL at 0.2 m and 0.1 m, loop
    precision / recall.

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}

    Introduced in notebook 06.
    """
    cols = [
        "Perception",
        "Configuration",
        "N",
        "Verified",
        "Final guess",
        "No stop",
        "Verified precision",
        "Verified recall",
        "Successes from final guesses",
        "SR@0.2m",
        "SPL@0.2m",
        "SR@0.1m",
        "SPL@0.1m",
        "Loop detections",
        "Precision (strict, exploring)",
        "Recall (exploring)",
        "Precision (lenient)",
        "Episodes with loops",
        "Recall (lenient)",
    ]
    rows = []
    for perception, p_runs in by_perception(runs).items():
        for cfg in RUN_CONFIGS:
            lines = p_runs.get(cfg)
            if not lines:
                continue
            stops = stop_counts(lines)
            sc = stop_scores(lines)
            recall = "–" if sc["reached"] is None else _ratio(sc["verified_ok"], sc["reached"])
            lp = loop_scores(lines)
            tslc = APPENDIX.get(cfg, (cfg,))[0] in ("tslc", "full")
            rows.append(
                [
                    perception,
                    cfg,
                    str(len(lines)),
                    str(stops["verified"]),
                    str(stops["final_guess"]),
                    str(stops["none"]),
                    _ratio(sc["verified_ok"], sc["verified"]),
                    recall,
                    _ratio(sc["guess_successes"], sc["successes"]),
                    _mean_pct(lines, "success_0p2m"),
                    _mean_pct(lines, "spl_0p2m"),
                    _mean_pct(lines, "success_0p1m"),
                    _mean_pct(lines, "spl_0p1m"),
                    str(lp["detections"]),
                    *_primary(lp, tslc),
                    _ratio(lp["detections_true"], lp["detections"]) if tslc else "– (no TSLC)",
                    str(lp["episodes_with_loops"]),
                    _ratio(lp["events_detected"], lp["events"]) if tslc else "– (no TSLC)",
                ]
            )
    notes = [
        "Stops: verified = STOP after a passed verification; final guess = STOP at the best"
        " candidate seen once the final-guess phase began (no threshold); no stop = step budget"
        " spent. Verified precision = successes at 1.0 m / verified stops; verified recall ="
        " successful verified stops / episodes that came within 1.0 m of the goal's view points"
        " at some step (– without the lines' goal_reached); successes from final guesses ="
        " final-guess successes / successes at 1.0 m. SR / SPL at 0.2 m (habitat-lab's default,"
        " IEVE's) and 0.1 m (habitat-lab's InstanceImageNav benchmark, Mod-IIN's success"
        " distance): means over episodes.",
        "Loop detection against ground-truth revisits computed from the world positions after"
        " the episode (never shown to the agent): a revisit is a return to within 1.0 m of a"
        " place visited at least 30 steps earlier after being more than 2.0 m away from it; a"
        " detection at step t is true when a revisit step lies in (t - 10, t], the signature"
        " interval, as in calibration. Precision = true / all detections;"
        " recall = detected loop events / true loop events (consecutive revisit steps form one"
        " event), summed over episodes; episodes with loops counts those with a true event."
        " These are the lenient figures.",
        "Primary loop figures: only revisits made while exploring count (each revisit is"
        " labelled with the agent's mode at that step: exploring, approaching, verifying,"
        " final guess; returns to a candidate are purposeful, not loops to detect), and a"
        " detection is true only when the place it matched (its matched signature's step)"
        " lies within 1.0 m (the revisit radius) of such a revisit in its window. Precision"
        " (strict, exploring) = those / all detections; recall (exploring) = exploring loop"
        " events (consecutive exploring revisit steps) with a strictly matched step / all.",
    ]
    return Table(
        cols,
        rows,
        "Stops and loop detections per configuration",
        notes,
        align="llrrrrrrrrrrrrrrrrr",
        wide=True,
        provenance=provenance_of(runs, RUN_CONFIGS),
    )
