"""t2nav calibrate: stratified subsets, the verify-threshold table and the TSLC sweep."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from t2nav.evaluation.calibration import stops as S
from t2nav.evaluation.calibration import sweeps as C
from t2nav.evaluation.calibration import variants as V
from t2nav.evaluation.calibration.episodes import encode_run, replay_data, stratified
from t2nav.evaluation.cli.calibrate import main as calibrate_main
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
    sub = stratified(eps, 8)
    assert len(sub) == 8
    assert {e.object_category for e in sub} == {"chair", "bed", "tv", "plant"}
    assert [e.episode_id for e in stratified(list(reversed(eps)), 8)] == [e.episode_id for e in sub]
    assert len(stratified(eps, 100)) == 30


def run(config, checks, d0=5.0, steps=100, poses=None, reached_t=None):
    path = np.linspace(0.0, 10.0, steps + 1)
    poses = np.zeros((steps, 3)) if poses is None else poses
    xz = poses[:, :2]
    return {
        "config": config,
        "checks": checks,
        "d0": d0,
        "path": path,
        "steps": steps,
        "revisits": true_revisits(np.vstack([xz, xz[-1:]])),
        "table": signature_table(poses, TSLCConfig(reduction="epsnet")),
        "reached_t": reached_t,
    }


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
    tau = C.choose_verify(list(rows.values()), ["baseline", "term"], metric="sr")
    # mean SR is 0.75 up to 0.45 (baseline 1, term 0.5) and 0.5 above 0.6; F1 ties from 0.3
    # to 0.45, so the higher threshold wins
    assert tau == 0.45
    assert rows[tau]["baseline"]["sr"] == 1.0 and rows[tau]["term"]["sr"] == 0.5


def test_tslc_sweep_finds_laps_and_reports_the_paper_setting():
    poses = laps_trajectory(3.0, radius=2.0, noise_m=0.02, seed=1)
    runs = [run("term", [], steps=len(poses), poses=poses)]
    rows = C.tslc_rows(runs, 0.5, 10, truth="lenient")
    assert len(rows) == len(C.THETA_GRID) * len(C.MIN_FEATURES_GRID) * len(C.EXCLUDE_GRID)
    paper = next(r for r in rows if C.setting(r) == C.PAPER_TSLC)
    assert paper["tp"] + paper["fn"] > 0  # the laps are true revisits
    best = C.choose_tslc(rows)
    assert best["min_features"] >= 1  # both diagrams must carry features
    top = max(r["f1"] for r in rows if r["min_features"] >= 1)
    assert best["f1"] >= top - C.F1_TOLERANCE and best["f1"] >= paper["f1"]
    assert all(0.0 <= r["episodes_fired"] <= 1.0 for r in rows)


def test_refuses_val(tmp_path):
    with pytest.raises(SystemExit, match="val"):
        calibrate_main(["--split", "val", "--out", str(tmp_path / "x.json")])
    with pytest.raises(SystemExit, match="configs"):
        calibrate_main(["--split", "ci", "--configs", "full", "--out", str(tmp_path / "x.json")])


def test_replay_data_round_trips_exactly_through_json():
    """The calibration lines' replay data give the sweeps the very same numbers."""
    import json

    rng = np.random.default_rng(0)
    t = np.linspace(0, 6 * np.pi, 120)
    poses = np.c_[2 * np.cos(t), 2 * np.sin(t), t] + rng.normal(0, 0.05, (120, 3))
    runs = [
        run("baseline", [(20, 0.6, False, 3.0), (60, 0.71234567891, False, 0.5)], 5.0, 120, poses),
        run("term", [(30, 0.8, False, float("inf")), (90, 0.2, True, 0.3)], 4.0, 120, poses, 88),
    ]
    lines = []
    modes = ["exploring"] * 80 + ["approaching"] * 41
    for r in runs:
        xz = rng.normal(0, 1, (121, 2))
        r.update(xz=np.round(xz, 4), exploring=np.array(modes) == "exploring")
        args = (r["d0"], r["checks"], r["path"], r["revisits"], r["table"], r["steps"])
        payload = encode_run(*args, r["reached_t"], xz=xz, modes=modes)
        line = {"config": r["config"], "scene_id": "s", "episode_id": "0", "object_category": "c"}
        lines.append(json.loads(json.dumps({**line, "calibration": payload}, allow_nan=False)))
    back = [replay_data(ln) for ln in lines]
    for a, b in zip(runs, back):
        assert b["checks"] == [tuple(c) for c in a["checks"]] and b["d0"] == a["d0"]
        assert b["reached_t"] == a["reached_t"]
        assert np.array_equal(a["path"], b["path"]) and np.array_equal(a["revisits"], b["revisits"])
        assert len(a["table"]) == len(b["table"]) > 0
        assert np.array_equal(a["xz"], b["xz"]) and np.array_equal(a["exploring"], b["exploring"])
        for x, y in zip(a["table"], b["table"]):
            assert (x.step, x.size) == (y.step, y.size)
            for f in ("cand", "cand_size", "distance"):
                assert np.array_equal(getattr(x, f), getattr(y, f))
    assert C.verify_rows(back) == C.verify_rows(runs)
    for truth in C.TRUTHS:
        assert C.tslc_rows(back, 0.7, 10, truth) == C.tslc_rows(runs, 0.7, 10, truth)


def test_calibrate_runs_through_the_runner_and_resumes(tmp_path, capsys):
    """One ci episode: the runner's result file is the cache; a rerun reuses it unchanged."""
    import importlib.util
    import json

    if importlib.util.find_spec("miniworld") is None:
        pytest.skip("MiniWorld is not installed: pip install 't2nav[sim]'")
    pytest.importorskip("torch")
    out = tmp_path / "cal.json"
    argv = [
        "--split",
        "ci",
        "--episodes",
        "1",
        "--configs",
        "baseline",
        "--workers",
        "1",
        "--max-steps",
        "60",
        "--out",
        str(out),
        "--no-progress",
        "--set",
        "tslc.r_search_m=2.5",
        "--approach-grid",
        "0.2,0.45",
    ]
    assert calibrate_main(argv) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    assert "chosen (best mean SPL)" in printed and "SR-optimal" in printed
    runs = tmp_path / "cal.runs" / "oracle"
    lines = [json.loads(x) for x in (runs / "baseline.jsonl").read_text().splitlines()]
    assert len(lines) == 1 and "calibration" in lines[0] and lines[0]["steps"] <= 60
    assert (runs / "baseline.config.yaml").is_file()
    assert "r_search_m: 2.5" in (runs / "baseline.config.yaml").read_text()
    doc = json.loads(out.read_text())
    other = runs / "approach_score=0.45" / "baseline.jsonl"  # the second variant's own runs
    assert (
        other.is_file()
        and "approach_score: 0.45" in other.with_suffix("").with_suffix(".config.yaml").read_text()
    )
    assert doc["variants"] == [
        {"approach_score": 0.2, "final_guess_frac": 0.6},
        {"approach_score": 0.45, "final_guess_frac": 0.6},
    ]
    assert len(doc["verify"]) == 2 * len(C.VERIFY_GRID)
    assert {r["commit"] for r in doc["verify"]} == {str(lines[0]["git_commit"] or "unknown")}
    assert doc["chosen"] in doc["verify"] and doc["sr_optimal"] in doc["verify"]
    assert doc["verify_score"] == doc["chosen"]["verify_score"]
    before = (runs / "baseline.jsonl").read_bytes()
    assert calibrate_main(argv) == 0
    assert (runs / "baseline.jsonl").read_bytes() == before  # resumed: nothing rerun
    again = json.loads(out.read_text())
    assert {k: v for k, v in again.items() if k != "wall_s"} == {
        k: v for k, v in doc.items() if k != "wall_s"
    }
    with pytest.raises(SystemExit, match="verify_score"):
        calibrate_main(argv + ["--set", "navigator.verify_score=0.5"])
    assert calibrate_main(argv + ["--set", "navigator.approach_score=0.3"]) == 2
    assert "--approach-grid and --set" in capsys.readouterr().err


def test_spl_choice_trades_sr_for_early_verified_stops():
    """Stopping early at the right object wins on SPL; waiting for the final guess on SR."""
    runs = [
        # the goal checked at step 10 (score 0.5, 0.4 m away); the final guess finds it again
        run("term", [(10, 0.5, False, 0.4), (90, 0.2, True, 0.4)], d0=2.0, reached_t=10),
        # a twin checked at step 10 (0.5, 3 m away); the final guess then finds the goal
        run("term", [(10, 0.5, False, 3.0), (90, 0.2, True, 0.4)], d0=2.0, reached_t=90),
    ]
    rows = C.verify_rows(runs)
    by = {r["verify_score"]: r for r in rows}
    low, high = by[0.5]["term"], by[0.95]["term"]
    assert (low["sr"], low["spl"]) == (0.5, 0.5)  # path 1 m <= d0 2 m: SPL 1 for the win
    assert high["sr"] == 1.0 and high["spl"] == pytest.approx(2.0 / 9.0)  # 9 m walked
    assert C.choose_verify(rows, ["term"]) == 0.5  # best SPL (ties: higher threshold)
    assert C.choose_verify(rows, ["term"], metric="sr") == 0.95
    # at 0.5: two verified stops, one right; only run 1 had reached the goal by its stop
    assert (low["verified"], low["verified_ok"], low["reached"]) == (2, 1, 1)
    assert low["verified_precision"] == 0.5 and low["verified_recall"] == 1.0
    assert low["guess_share"] == 0.0
    # at 0.95: both final guesses succeed, no verified stop; both reached the goal
    assert high["verified_precision"] is None and high["verified_recall"] == 0.0
    assert high["reached"] == 2 and high["guess_share"] == 1.0
    with pytest.raises(ValueError, match="metric"):
        C.choose_verify(rows, ["term"], metric="f1")


def test_stop_outcome_reached_up_to_the_stop_only():
    r = run("term", [(30, 0.9, False, 2.0)], reached_t=40)
    assert S.stop_outcome(r, 0.5)["reached"] is False  # stopped at 30, reached only at 40
    assert S.stop_outcome(r, 0.95) == {"t": None, "kind": "none", "success": False, "reached": True}
    r.pop("reached_t")  # lines of an older kit: recall unknown, not 0
    assert S.stop_outcome(r, 0.5)["reached"] is None
    assert S.stop_summary([S.stop_outcome(r, 0.5)])["verified_recall"] is None


def test_variant_grids_and_folders(tmp_path):
    assert V.parse_grid("0.2,0.3,0.4", "--approach-grid", 0.0, 1.0) == (0.2, 0.3, 0.4)
    assert V.parse_grid(None, "--approach-grid", 0.0, 1.0) is None
    for bad, msg in (("0.2,x", "not a number"), ("1.5", "outside"), ("0.2,0.2", "repeated")):
        with pytest.raises(ValueError, match=f"--guess-grid.*{msg}|{msg}"):
            V.parse_grid(bad, "--guess-grid", 0.0, 1.0)
    grid = V.variants((0.2, 0.3), (0.8, 0.9))
    assert len(grid) == 4 and grid[0] == {V.APPROACH_KEY: 0.2, V.GUESS_KEY: 0.8}
    base = {V.APPROACH_KEY: 0.3, V.GUESS_KEY: 0.8}
    assert V.variant_dir(tmp_path, base, base) == tmp_path
    assert V.variant_dir(tmp_path, grid[0], base) == tmp_path / "approach_score=0.2"
    assert V.variant_dir(tmp_path, grid[1], base).name == "approach_score=0.2,final_guess_frac=0.9"
