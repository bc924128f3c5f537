"""``t2nav calibrate``: set the agent's verify threshold and TSLC's settings on the train split.

One run per perception (``--perception oracle | learned``) on a stratified subset of a split
(``train`` by default; ``val`` is refused). Each episode runs once per configuration without
TSLC (``baseline``, ``term``) at ``verify_score = inf``: every candidate reached is checked
and rejected until the final guess. From those runs, exactly and without rerunning:

- **verify_score**: each threshold's outcome is replayed from the checks
  (:func:`t2nav.navigation.verification.replay_threshold`): success rate, SPL, stop kinds
  and precision / recall / F1 of the checks (positive = stopping there succeeds, within
  1.0 m of the goal's view points). The chosen value maximises the mean success rate over
  the configurations (ties: F1, then the higher threshold).
- **TSLC** (``theta_w``, ``min_features``, ``exclude_recent_signatures``): the detector is
  replayed on each path up to the stop the chosen threshold gives (:mod:`t2nav.topology.sweep`;
  without TSLC the paths do not depend on its setting) and scored against ground-truth
  revisits (:mod:`t2nav.topology.revisits`: within 1.0 m of a place visited >= 30 steps
  earlier after > 2 m away, counted over the steps since the previous signature). The choice
  is :func:`choose_tslc`'s; the paper's setting (theta_w 2.0, guards 0 / 0) is shown beside.

Introduced in notebook 06.
"""

from __future__ import annotations

import argparse
import itertools
import json
import multiprocessing as mp
import pickle
import subprocess
import sys
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np

from t2nav.agent.agent import T2NavAgent
from t2nav.agent.config import AgentConfig
from t2nav.agent.detector import build_detector
from t2nav.agent.episode import run_episode
from t2nav.navigation.verification import replay_threshold
from t2nav.topology.revisits import decision_labels, pr_counts, pr_summary, true_revisits
from t2nav.topology.sweep import signature_table, table_decisions
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import load_split
from t2nav.worlds.minihouse import MiniHouseWorld

VERIFY_GRID = tuple(round(0.30 + 0.025 * i, 3) for i in range(27))  # 0.30 .. 0.95
THETA_GRID = (0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)
MIN_FEATURES_GRID = (0, 1, 2, 3)
EXCLUDE_GRID = (0, 3, 6, 9, 12)
PAPER_TSLC = (2.0, 0, 0)
F1_TOLERANCE = 0.02
SUCCESS_M = 1.0
_W: dict = {}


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


def _init(perception: str, world_config: WorldConfig) -> None:
    if perception == "learned":
        import torch  # before any GL context (torch after GL segfaults here)

        torch.set_num_threads(1)
    try:
        _W["world"] = MiniHouseWorld(world_config, render_ids=perception == "oracle")
    except TypeError:  # a world without the id-pass switch
        _W["world"] = MiniHouseWorld(world_config)


def run_calibration_episode(task) -> dict:
    """One episode at ``verify_score = inf``: its checks, path and signature table.

    Introduced in notebook 06.
    """
    config, ep, agent_config = task
    world = _W["world"]
    if "detector" not in _W:  # built once per worker (learned weights load once)
        _W["detector"] = build_detector(agent_config)
    agent = T2NavAgent(agent_config, world.config, detector=_W["detector"])
    rec = run_episode(world, ep, agent, seed=0)
    pos = rec.positions
    checks = [
        (t, s, fg, float(world.geodesic_distance_to_goal(pos[t])))
        for t, _, s, fg in agent.navigator.verifier.history
    ]
    step = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))]
    poses = np.array([s.pose for s in rec.agent.steps], dtype=float).reshape(-1, 3)
    return {
        "config": config,
        "key": f"{ep.scene_id}/{ep.episode_id}",
        "category": ep.object_category,
        "d0": float(world.geodesic_distance_to_goal(pos[0])),
        "checks": checks,
        "path": step,
        "revisits": true_revisits(pos[:, [0, 2]]),  # the one definition (its defaults)
        "table": signature_table(poses, agent_config.tslc),
        "steps": len(rec.actions),
    }


def verify_rows(runs: list[dict]) -> list[dict]:
    """Outcome of each threshold of :data:`VERIFY_GRID` per configuration (and pooled).

    Introduced in notebook 06.
    """
    rows = []
    for tau in VERIFY_GRID:
        row: dict = {"verify_score": tau}
        for cfg in sorted({r["config"] for r in runs}) + ["all"]:
            rs = [r for r in runs if cfg in ("all", r["config"])]
            sr, spl, kinds, counts = [], [], defaultdict(int), {"tp": 0, "fp": 0, "fn": 0}
            for r in rs:
                t, kind, ok = replay_threshold(r["checks"], tau, SUCCESS_M)
                kinds[kind] += 1
                sr.append(float(ok))
                length = r["path"][t] if t is not None else 0.0
                spl.append(float(ok) * r["d0"] / max(r["d0"], length, 1e-9))
                for _, s, fg, d in r["checks"]:
                    if not fg:
                        c = pr_counts([s >= tau], [d < SUCCESS_M])
                        for k in counts:
                            counts[k] += c[k]
            row[cfg] = {"sr": float(np.mean(sr)), "spl": float(np.mean(spl)), **dict(kinds),
                        **counts, **pr_summary(counts)}  # fmt: skip
        rows.append(row)
    return rows


def choose_verify(rows: list[dict], configs: list[str]) -> float:
    """The threshold with the best mean success rate (ties: F1 of the checks, higher value).

    Introduced in notebook 06.
    """

    def key(row):
        sr = np.mean([row[c]["sr"] for c in configs])
        return (round(float(sr), 9), round(row["all"]["f1"] or 0.0, 9), row["verify_score"])

    return max(rows, key=key)["verify_score"]


def tslc_rows(runs: list[dict], tau: float, interval: int) -> list[dict]:
    """P / R / F1 of every TSLC setting on the trajectories up to the stop at ``tau``.

    Introduced in notebook 06.
    """
    cut = []
    for r in runs:
        t, _, _ = replay_threshold(r["checks"], tau, SUCCESS_M)
        end = r["steps"] if t is None else t
        cut.append(([row for row in r["table"] if row.step <= end], r["revisits"][: end + 1]))
    rows = []
    for theta, mf, ex in itertools.product(THETA_GRID, MIN_FEATURES_GRID, EXCLUDE_GRID):
        counts, fired, n_det = {"tp": 0, "fp": 0, "fn": 0, "n": 0}, 0, 0
        for table, rv in cut:
            steps, det, _ = table_decisions(table, theta, mf, ex)
            c = pr_counts(det, decision_labels(rv, steps, interval))
            for k in counts:
                counts[k] += c[k]
            fired += int(det.any())
            n_det += int(det.sum())
        rows.append({"theta_w": theta, "min_features": mf, "exclude_recent_signatures": ex,
                     **counts, **pr_summary(counts), "detections": n_det,
                     "episodes_fired": fired / max(len(cut), 1)})  # fmt: skip
    return rows


def choose_tslc(rows: list[dict]) -> dict:
    """The TSLC setting to ship: among those with ``min_features >= 1`` (both diagrams must
    carry features, a requirement rather than a tunable), the ones within
    :data:`F1_TOLERANCE` of the best F1 (about its sampling error with a few hundred true
    revisits) are ties, and the tie closest to the paper's values wins, then the most precise.

    Introduced in notebook 06.
    """
    ok = [r for r in rows if r["min_features"] >= 1]
    best = max(r["f1"] or 0.0 for r in ok)

    def key(r):
        away = sum(a != b for a, b in zip(_setting(r), PAPER_TSLC))
        return (-away, round(r["precision"] or 0.0, 9), round(r["f1"] or 0.0, 9))

    return max((r for r in ok if (r["f1"] or 0.0) >= best - F1_TOLERANCE), key=key)


def _setting(r) -> tuple:
    return (r["theta_w"], r["min_features"], r["exclude_recent_signatures"])


def _commit() -> str:
    cmd = ["git", "rev-parse", "HEAD"]
    try:
        return subprocess.run(cmd, capture_output=True, text=True, cwd=Path(__file__).parent,
                              check=True).stdout.strip()  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _fmt(v) -> str:
    return "  -  " if v is None else f"{v:5.3f}"


def print_tables(doc: dict) -> None:
    """Print the verify and TSLC tables of a calibration ``doc`` (the JSON written).

    Introduced in notebook 06.
    """
    cfgs = doc["configs"]
    print(f"verify_score on {doc['split']} ({doc['perception']}, {doc['episodes']} episodes)")
    print("tau    " + "".join(f"{c + ' SR':>13}" for c in cfgs) + "   P     R     F1   fg/none")
    for r in doc["verify"]:
        a = r["all"]
        kinds = f"{a.get('final_guess', 0)}/{a.get('none', 0)}"
        srs = "".join(f"{r[c]['sr']:13.3f}" for c in cfgs)
        prf = f"{_fmt(a['precision'])} {_fmt(a['recall'])} {_fmt(a['f1'])}"
        print(f"{r['verify_score']:.3f}{srs}  {prf}  {kinds}")
    print(f"chosen verify_score = {doc['verify_score']} (the old stop_score was 0.55)\n")
    print("TSLC (theta_w, min_features, exclude_recent): P R F1 detections episodes_fired")
    best = doc["tslc_chosen"]
    for r in doc["tslc"]:
        mark = " <- chosen" if r is best or _setting(r) == _setting(best) else ""
        mark += " <- paper" if _setting(r) == PAPER_TSLC else ""
        if r["min_features"] in (0, 1, 2) or mark:
            prf = f"{_fmt(r['precision'])} {_fmt(r['recall'])} {_fmt(r['f1'])}"
            print(f"{_setting(r)!s:<16} {prf} {r['detections']:5d} {r['episodes_fired']:.2f}{mark}")


def _run_all(tasks, workers: int, perception: str, wc) -> tuple[list[dict], float]:
    t0 = time.time()
    runs = []
    with mp.get_context("spawn").Pool(workers, _init, (perception, wc)) as pool:
        for i, r in enumerate(pool.imap(run_calibration_episode, tasks), 1):
            runs.append(r)
            if i % 10 == 0 or i == len(tasks):
                print(f"{i}/{len(tasks)} runs, {time.time() - t0:.0f} s", file=sys.stderr)
    return runs, time.time() - t0


def main(argv: list[str] | None = None) -> int:
    """``t2nav calibrate``. Introduced in notebook 06."""
    ap = argparse.ArgumentParser(prog="t2nav calibrate", description=__doc__.split("\n\n")[0])
    ap.add_argument("--split", default="train")
    ap.add_argument("--perception", choices=("oracle", "learned"), default="oracle")
    ap.add_argument("--episodes", type=int, default=48, help="stratified subset size")
    ap.add_argument("--configs", default="baseline,term")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-steps", type=int, default=None, help="override the world's budget")
    ap.add_argument("--weights", default=None, help="learned detector weights (default shipped)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads of the detector")
    ap.add_argument("--episodes-root", default=None)
    ap.add_argument("--out", required=True, help="JSON file to write")
    ap.add_argument("--runs", default=None, help="pickle of the raw runs: written after "
                    "running, read instead of running when it exists")  # fmt: skip
    args = ap.parse_args(argv)
    if args.split == "val":
        raise SystemExit("t2nav calibrate: never tune on val; use train (or ci)")
    configs = args.configs.split(",")
    if any(c not in ("baseline", "term") for c in configs):
        raise SystemExit("t2nav calibrate: --configs must be baseline and/or term (no TSLC)")
    wc = replace(WorldConfig(), **({} if args.max_steps is None else {"max_steps": args.max_steps}))
    eps = stratified(load_split(args.episodes_root, args.split).episodes, args.episodes)
    commit = _commit()
    cfg0 = AgentConfig(perception=args.perception, verify_score=float("inf"),
                       detector_weights=args.weights, detector_threads=args.threads)  # fmt: skip
    tasks = [(c, ep, AgentConfig.ablation(c, **_fields(cfg0))) for ep in eps for c in configs]
    keys = [f"{e.scene_id}/{e.episode_id}" for e in eps]
    if args.runs and Path(args.runs).is_file():  # re-analyse the raw runs of an earlier call
        with open(args.runs, "rb") as f:
            saved = pickle.load(f)
        if saved["keys"] != keys or saved["perception"] != args.perception:
            raise SystemExit(f"t2nav calibrate: {args.runs} holds other episodes or perception")
        runs, wall, commit = saved["runs"], saved["wall_s"], saved["commit"]
    else:
        runs, wall = _run_all(tasks, args.workers, args.perception, wc)
        if args.runs:
            with open(args.runs, "wb") as f:
                pickle.dump({"runs": runs, "wall_s": wall, "commit": commit, "keys": keys,
                             "perception": args.perception}, f)  # fmt: skip
    vrows = verify_rows(runs)
    tau = choose_verify(vrows, configs)
    trows = tslc_rows(runs, tau, cfg0.tslc.interval_steps)
    doc = {"split": args.split, "perception": args.perception, "episodes": len(eps),
           "keys": keys, "configs": configs, "max_steps": wc.max_steps, "commit": commit,
           "wall_s": round(wall, 1),
           "steps": int(sum(r["steps"] for r in runs)), "verify": vrows, "verify_score": tau,
           "tslc": trows, "tslc_chosen": choose_tslc(trows),
           "tslc_paper": next(r for r in trows if _setting(r) == PAPER_TSLC)}  # fmt: skip
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(doc, indent=1))
    print_tables(doc)
    print(f"\n{len(tasks)} runs, {doc['steps']} steps in {wall:.0f} s; wrote {args.out}")
    return 0


def _fields(cfg: AgentConfig) -> dict:
    keys = ("perception", "verify_score", "detector_weights", "detector_threads")
    return {k: getattr(cfg, k) for k in keys}
