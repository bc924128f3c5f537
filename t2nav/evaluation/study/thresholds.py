"""Stage 2 of the readings study: each headline configuration's verify threshold, replayed.

A run at ``verify_score = inf`` checks and rejects every candidate it reaches until the final
guess; the same episode at a finite threshold follows the same steps up to its first check that
passes (nothing else reads the threshold; a TeRM reading's objection enters the replayed score,
:meth:`t2nav.navigation.verification.Verifier.judge`), so every threshold's outcome is exact from
one run (:func:`t2nav.navigation.verification.replay_threshold`).

Introduced in notebook 08.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from t2nav.evaluation.calibration.stops import stop_outcome
from t2nav.evaluation.metrics.episode import SUCCESS_DISTANCES_M
from t2nav.evaluation.runs.episode import play, result_line
from t2nav.evaluation.study.select import choose

__all__ = ["choose_threshold", "threshold_line", "threshold_rows"]


def threshold_line(job, world, episode, distractors=0, data_hash="", provenance=None) -> dict:
    """The episode's result line plus ``"replay"``: its checks (step, unrounded replayed score,
    final guess, geodesic distance to the goal's view points in m), the cumulative path length
    per step (m), the start distance ``d0`` (m) and the first step within 1.0 m of the goal.

    The :class:`~t2nav.evaluation.runs.job.EvalJob` ``line_fn`` of stage 2.

    Introduced in notebook 08.
    """
    cov: list = []
    agent, record, wall = play(job, world, episode, coverage=cov)
    pos = record.positions
    checks = [
        [int(t), float(s), bool(fg), float(world.geodesic_distance_to_goal(pos[t]))]
        for t, _, s, fg in agent.navigator.verifier.history
    ]
    path = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))]
    near = [float(world.geodesic_distance_to_goal(p)) < SUCCESS_DISTANCES_M[0] for p in pos]
    line = result_line(
        job, world, episode, record, wall, distractors, data_hash, provenance, cov[0]
    )
    line["replay"] = {
        "checks": checks,
        "path": [float(v) for v in path],
        "d0": float(world.geodesic_distance_to_goal(pos[0])),
        "reached_t": int(np.argmax(near)) if any(near) else None,
    }
    return line


def threshold_rows(lines: Sequence[dict], grid: Sequence[float]) -> list[dict]:
    """SR and SPL at 1 m (fractions) of ``lines`` (stage-2 lines, one configuration) at each
    verify threshold of ``grid``, with the stop kinds.

    Introduced in notebook 08.
    """
    runs = [ln["replay"] for ln in lines]
    rows = []
    for tau in grid:
        sr, spl, kinds = [], [], {}
        for r in runs:
            out = stop_outcome(r, float(tau), SUCCESS_DISTANCES_M[0])
            t, ok = out["t"], bool(out["success"])
            length = r["path"][t] if t is not None else 0.0
            sr.append(float(ok))
            spl.append(float(ok) * r["d0"] / max(r["d0"], length, 1e-9))
            kinds[out["kind"]] = kinds.get(out["kind"], 0) + 1
        n = len(runs)
        rows.append(
            {
                "verify_score": float(tau),
                "n": n,
                "sr": float(np.mean(sr)),
                "spl": float(np.mean(spl)),
                "stop_kinds": dict(sorted(kinds.items())),
            }
        )
    return rows


def choose_threshold(rows: Sequence[dict]) -> dict:
    """The row chosen by the study's rule (best SR, SPL within one episode), the lowest
    threshold on a remaining tie.

    Introduced in notebook 08.
    """
    ordered = sorted(rows, key=lambda r: r["verify_score"])
    return ordered[choose(ordered)]
