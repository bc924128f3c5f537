"""t2nav calibrate: stratified subsets, the verify-threshold table and the TSLC sweep."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from t2nav.evaluation.calibration import sweeps as C
from t2nav.topology import TSLCConfig
from t2nav.topology.revisits import true_revisits
from t2nav.topology.sweep import signature_table
from t2nav.topology.synthetic import laps_trajectory


def fake_episodes():
    eps = []
    for i in range(30):
        cat = ["chair", "bed", "tv"][i % 3] if i < 27 else "plant"
        eps.append(SimpleNamespace(scene_id=f"s{i % 5}", episode_id=str(i), object_category=cat))
    return eps


def test_stratified_covers_every_category_and_is_deterministic():
    eps = fake_episodes()
    sub = C.stratified(eps, 8)
    assert len(sub) == 8
    assert {e.object_category for e in sub} == {"chair", "bed", "tv", "plant"}
    assert [e.episode_id for e in C.stratified(list(reversed(eps)), 8)] == [
        e.episode_id for e in sub
    ]
    assert len(C.stratified(eps, 100)) == 30


def run(config, checks, d0=5.0, steps=100, poses=None):
    path = np.linspace(0.0, 10.0, steps + 1)
    poses = np.zeros((steps, 3)) if poses is None else poses
    xz = poses[:, :2] if poses is not None else np.zeros((steps, 2))
    return {"config": config, "checks": checks, "d0": d0, "path": path, "steps": steps,
            "revisits": true_revisits(np.vstack([xz, xz[-1:]])),
            "table": signature_table(poses, TSLCConfig(reduction="epsnet"))}  # fmt: skip


def test_verify_table_and_choice():
    # a distractor checked first (score 0.6, 3 m away), the goal second (0.7, 0.5 m away)
    runs = [
        run("term", [(20, 0.6, False, 3.0), (50, 0.7, False, 0.5)]),
        run("term", [(30, 0.8, False, 0.4)]),
        run("baseline", [(40, 0.45, False, 0.3), (90, 0.2, True, 2.0)]),
    ]
    rows = {r["verify_score"]: r for r in C.verify_rows(runs)}
    assert rows[0.5]["term"]["sr"] == 0.5  # stops at the distractor in run 1
    assert rows[0.65]["term"]["sr"] == 1.0
    assert rows[0.65]["baseline"]["sr"] == 0.0  # 0.45 rejected, final guess at 2 m
    assert rows[0.65]["baseline"]["final_guess"] == 1
    assert rows[0.4]["baseline"]["sr"] == 1.0
    a = rows[0.65]["all"]
    assert (a["tp"], a["fp"], a["fn"]) == (2, 0, 1)
    spl = rows[0.65]["term"]["spl"]
    assert spl == pytest.approx(np.mean([5.0 / 5.0, 5.0 / 5.0]))  # path 10 * t / 100 <= d0
    tau = C.choose_verify(list(rows.values()), ["baseline", "term"])
    # mean SR is 0.75 up to 0.45 (baseline 1, term 0.5) and 0.5 above 0.6; F1 ties from 0.3
    # to 0.45, so the higher threshold wins
    assert tau == 0.45
    assert rows[tau]["baseline"]["sr"] == 1.0 and rows[tau]["term"]["sr"] == 0.5


def test_tslc_sweep_finds_laps_and_reports_the_paper_setting():
    poses = laps_trajectory(3.0, radius=2.0, noise_m=0.02, seed=1)
    runs = [run("term", [], steps=len(poses), poses=poses)]
    rows = C.tslc_rows(runs, 0.5, 10)
    assert len(rows) == len(C.THETA_GRID) * len(C.MIN_FEATURES_GRID) * len(C.EXCLUDE_GRID)
    paper = next(r for r in rows if C._setting(r) == C.PAPER_TSLC)
    assert paper["tp"] + paper["fn"] > 0  # the laps are true revisits
    best = C.choose_tslc(rows)
    assert best["min_features"] >= 1  # both diagrams must carry features
    top = max(r["f1"] for r in rows if r["min_features"] >= 1)
    assert best["f1"] >= top - C.F1_TOLERANCE and best["f1"] >= paper["f1"]
    assert all(0.0 <= r["episodes_fired"] <= 1.0 for r in rows)


def test_refuses_val(tmp_path):
    with pytest.raises(SystemExit, match="val"):
        C.main(["--split", "val", "--out", str(tmp_path / "x.json")])
    with pytest.raises(SystemExit, match="configs"):
        C.main(["--split", "ci", "--configs", "full", "--out", str(tmp_path / "x.json")])


def test_reanalysis_from_saved_runs(tmp_path):
    import json
    import pickle

    from t2nav.worlds.episodes import load_split

    eps = C.stratified(load_split(None, "ci").episodes, 2)
    keys = [f"{e.scene_id}/{e.episode_id}" for e in eps]
    runs = [run("term", [(30, 0.8, False, 0.4)]), run("baseline", [(40, 0.5, False, 2.0)])]
    saved = {"runs": runs, "wall_s": 1.0, "commit": "abc", "keys": keys, "perception": "oracle"}
    (tmp_path / "runs.pkl").write_bytes(pickle.dumps(saved))
    out = tmp_path / "cal.json"
    argv = ["--split", "ci", "--episodes", "2", "--runs", str(tmp_path / "runs.pkl"),
            "--out", str(out)]  # fmt: skip
    assert C.main(argv) == 0
    doc = json.loads(out.read_text())
    assert doc["commit"] == "abc" and doc["keys"] == keys
    assert doc["verify_score"] > 0.5  # 0.5 stops baseline at a distractor 2 m away
    with pytest.raises(SystemExit, match="other episodes"):
        C.main(["--split", "ci", "--episodes", "1", "--runs", str(tmp_path / "runs.pkl"),
                "--out", str(out)])  # fmt: skip
