"""Calibration runs: the stratified subset and the replay data each run's line carries.

``t2nav calibrate`` runs each episode once per configuration without TSLC at
``verify_score = inf`` through the evaluation's own runner
(:func:`t2nav.evaluation.runs.runner.evaluate`: its worker pool, its resumable result files
as the cache, its git provenance). :func:`calibration_line` is the job's ``line_fn``: the
episode's ordinary result line plus ``"calibration"``, what the sweeps replay exactly
(:func:`replay_data`): every verification check with its unrounded score and the geodesic
distance from the agent to the goal at that step, the cumulative path length per step, the
first step at which the agent was within 1.0 m of the goal's view points (``reached_t``, from
the world positions; the denominator of the verified recall), the ground-truth revisits, the
ground-plane positions and the agent's mode per position (for the strict, exploring-mode loop
truth, :func:`t2nav.topology.revisits.strict_labels`) and the TSLC signature table of the path.

Introduced in notebook 06.
"""

from __future__ import annotations

import math
from collections import defaultdict
from typing import Any

import numpy as np

from t2nav.evaluation.metrics.episode import SUCCESS_DISTANCES_M
from t2nav.evaluation.metrics.loops import position_modes
from t2nav.evaluation.runs.episode import play, result_line
from t2nav.topology.revisits import true_revisits
from t2nav.topology.sweep import SignatureRow, signature_table


def stratified(episodes, n: int) -> list:
    """``n`` episodes spread over strata (category x look-alike flag, round robin) and, within
    one, evenly over the split's order.

    Introduced in notebook 06.
    """
    by: dict[tuple, list] = defaultdict(list)
    for ep in sorted(episodes, key=lambda e: (e.scene_id, e.episode_id)):
        info = getattr(ep, "info", None) or {}
        by[(ep.object_category, bool(info.get("lookalike", False)))].append(ep)
    cats = sorted(by)
    quota = {c: 0 for c in cats}
    for i in range(min(n, len(episodes))):
        free = [c for c in cats if quota[c] < len(by[c])]
        quota[free[i % len(free)]] += 1
    out = []
    for c in cats:
        idx = np.linspace(0, len(by[c]) - 1, quota[c]).round().astype(int) if quota[c] else []
        out += [by[c][j] for j in sorted(set(int(j) for j in idx))]
    return out


def _num(v: float) -> Any:
    """A float for JSON: itself, or its text when not finite (``float()`` reads it back)."""
    v = float(v)
    return v if math.isfinite(v) else str(v)


def calibration_line(job, world, episode, distractors=0, data_hash="", provenance=None) -> dict:
    """The episode's result line plus ``"calibration"``: its replay data (JSON).

    The :class:`~t2nav.evaluation.runs.job.EvalJob` ``line_fn`` of ``t2nav calibrate``; the
    job's agent configuration carries ``verify_score = inf`` and the TSLC settings whose
    signatures are tabulated.

    Introduced in notebook 06.
    """
    cov: list = []
    agent, record, wall = play(job, world, episode, coverage=cov)
    pos = record.positions
    checks = [
        (t, s, fg, float(world.geodesic_distance_to_goal(pos[t])))
        for t, _, s, fg in agent.navigator.verifier.history
    ]
    step = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))]
    poses = np.array([s.pose for s in record.agent.steps], dtype=float).reshape(-1, 3)
    table = signature_table(poses, job.agent_config.tslc)
    line = result_line(
        job, world, episode, record, wall, distractors, data_hash, provenance, cov[0]
    )
    d0 = float(world.geodesic_distance_to_goal(pos[0]))
    revisits = true_revisits(pos[:, [0, 2]])  # the one definition (its defaults)
    near = [float(world.geodesic_distance_to_goal(p)) < SUCCESS_DISTANCES_M[0] for p in pos]
    first = int(np.argmax(near)) if any(near) else None
    line["calibration"] = encode_run(
        d0,
        checks,
        step,
        revisits,
        table,
        len(record.actions),
        first,
        xz=pos[:, [0, 2]],
        modes=position_modes(record),
    )
    return line


def encode_run(
    d0: float,
    checks,
    path,
    revisits,
    table,
    steps: int | None = None,
    reached_t=None,
    xz=None,
    modes=None,
) -> dict:
    """The replay data of one run as JSON (exact: floats keep every digit).

    Parameters
    ----------
    d0 : geodesic start distance, m
    checks : list of (t, score, final_guess, distance m)
    path : (T,) float array, cumulative path length per step, m
    revisits : (T,) bool array, ground-truth revisit steps (:func:`true_revisits`'s defaults)
    table : list of :class:`~t2nav.topology.sweep.SignatureRow`
    steps : actions taken (default ``T - 1``)
    reached_t : int or None, first step within 1.0 m of the goal's view points (None: never)
    xz : (T, 2) float array, ground-plane world positions, m (optional; rounded to 0.1 mm)
    modes : (T,) str, the agent's mode per position (optional)

    Introduced in notebook 06.
    """
    extra = {}
    if xz is not None:
        extra["xz"] = [[round(float(a), 4), round(float(b), 4)] for a, b in np.asarray(xz)]
    if modes is not None:
        extra["modes"] = [str(m) for m in modes]
    return {
        "reached_t": None if reached_t is None else int(reached_t),
        **extra,
        "d0": _num(d0),
        "checks": [[int(t), float(s), bool(fg), _num(d)] for t, s, fg, d in checks],
        "path": [float(x) for x in path],
        "revisits": np.flatnonzero(np.asarray(revisits, dtype=bool)).tolist(),
        "revisits_n": int(len(revisits)),
        "table": [
            [
                int(r.step),
                int(r.size),
                np.asarray(r.cand).tolist(),
                np.asarray(r.cand_size).tolist(),
                [_num(d) for d in r.distance],
            ]
            for r in table
        ],
        "steps": int(len(path) - 1 if steps is None else steps),
    }


def replay_data(line: dict) -> dict:
    """The run of one calibration line as the sweeps read it.

    Returns
    -------
    dict with ``config``, ``key``, ``category``, ``d0`` (m), ``checks`` (list of (t, score,
    final_guess, distance m)), ``path`` ((T,) float array, cumulative path length per step,
    m), ``revisits`` ((T,) bool array), ``table`` (list of
    :class:`~t2nav.topology.sweep.SignatureRow`), ``steps``, ``reached_t`` (int or None;
    absent in lines of an older kit) and, for lines that carry them, ``xz`` ((T, 2) float
    array, m) and ``exploring`` ((T,) bool array: mode exploring); both None otherwise (lines
    written before issue 18).

    Introduced in notebook 06.
    """
    c = line["calibration"]
    path = np.asarray(c["path"], dtype=float)
    revisits = np.zeros(int(c["revisits_n"]), dtype=bool)
    revisits[np.asarray(c["revisits"], dtype=int)] = True
    table = [
        SignatureRow(
            int(step),
            int(size),
            np.asarray(cand, dtype=int),
            np.asarray(cand_size, dtype=int),
            np.asarray([float(d) for d in dist], dtype=float),
        )
        for step, size, cand, cand_size, dist in c["table"]
    ]
    extra = {"reached_t": c["reached_t"]} if "reached_t" in c else {}
    return {
        **extra,
        "config": line["config"],
        "key": f"{line['scene_id']}/{line['episode_id']}",
        "category": line["object_category"],
        "d0": float(c["d0"]),
        "checks": [(int(t), float(s), bool(fg), float(d)) for t, s, fg, d in c["checks"]],
        "path": path,
        "revisits": revisits,
        "table": table,
        "steps": int(c["steps"]),
        "xz": np.asarray(c["xz"], dtype=float) if "xz" in c else None,
        "exploring": np.asarray(c["modes"]) == "exploring" if "modes" in c else None,
    }
