"""Table II's appendix: full T²-Nav with its final guesses switched off, per perception.

``full-noguess`` is full T²-Nav with ``AgentConfig.final_guess = "off"``: the agent never
returns to the best candidate seen late in the episode, so every success it scores is a
verified stop. Beside full T²-Nav under the same perception, its row shows what the final
guesses add (paired Δ on the same episodes, its interval resampling houses as Table II's, the
episode-level one beside it) and how each run's episodes ended.

Introduced in notebook 06.
"""

from __future__ import annotations

from t2nav.evaluation.reporting.provenance_caption import bootstrap_intervals, provenance_of
from t2nav.evaluation.reporting.stats import clustered_difference, summarize
from t2nav.evaluation.reporting.stops_loops import stop_counts
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.runs.folders import by_perception

__all__ = ["LABELS", "table_two_appendix"]

#: The appendix's configurations and their row labels.
LABELS = {"full": "T²-Nav", "full-noguess": "T²-Nav, final guesses off"}


def table_two_appendix(runs: dict, n_resamples: int = 10_000, seed: int = 0) -> Table:
    """Full T²-Nav and full T²-Nav with final guesses off, per perception (SR / SPL at 1.0 m,
    paired Δ of the second to the first, stop kinds).

    Parameters
    ----------
    runs : {perception: {config: result lines}} or one run's {config: result lines}

    Introduced in notebook 06.
    """
    cols = ["Perception", "Configuration", "N", "SR", "SPL", "ΔSR", "ΔSR ep.", "ΔSPL", "ΔSPL ep."]
    cols += ["Verified", "Final guess", "No stop"]
    rows = []
    for perception, p_runs in by_perception(runs).items():
        full = p_runs.get("full")
        for cfg, label in LABELS.items():
            lines = p_runs.get(cfg)
            if not lines:
                rows.append([perception, label, "0", "not run", "not run"] + ["–"] * 7)
                continue
            s = summarize(lines, n_resamples=n_resamples, seed=seed)
            deltas = ["–"] * 4
            if cfg != "full" and full:
                deltas = []
                for field in ("success_1m", "spl_1m"):
                    d = clustered_difference(lines, full, field, 0.95, n_resamples, seed)
                    deltas += [d.houses.signed(), d.episodes.interval()]
            stops = stop_counts(lines)
            rows.append(
                [perception, label, str(s.n), s["success_1m"].fmt(1), s["spl_1m"].fmt(1)]
                + deltas
                + [str(stops["verified"]), str(stops["final_guess"]), str(stops["none"])]
            )
    notes = [
        "Final guesses off (AgentConfig.final_guess = off): the agent never returns to the best"
        " candidate seen once candidates were rejected late in the episode or no frontier is"
        " left; it explores until it verifies a candidate or the step budget ends.",
        "SR / SPL within 1.0 m, mean in percent with 95% percentile-bootstrap intervals over"
        f" episodes ({n_resamples} resamples, seed {seed}); Δ is the paired difference to full"
        " T²-Nav with the same perception, on the same episodes. Δ's interval resamples houses"
        " (scene_id), keeping each house's episodes and their pairing, as Table II's; 'ep.' is"
        " the episode-level interval of the same Δ.",
    ]
    caption = "Table II, appendix: full T²-Nav with and without final guesses (%)"
    prov = provenance_of(runs, tuple(LABELS), bootstrap_intervals(n_resamples, seed))
    return Table(cols, rows, caption, notes, align="ll" + "r" * 10, wide=True, provenance=prov)
