"""The evaluate / tables / reproduce commands: argument handling and clear failures."""

from __future__ import annotations

import pytest

from t2nav import cli
from t2nav.evaluation.runs import files as RF
from t2nav.evaluation.runs import lines as R


def _line(cfg, i, s):
    return R.make_line(
        episode_id=str(i), scene_id="h", object_category="chair", split="embedded/val",
        config=cfg, perception="oracle", config_hash="h" + cfg, seed=0, success_1m=s,
        spl_1m=0.5 * s, success_0p1m=False, spl_0p1m=0.0, distance_to_goal_m=0.5,
        success_0p2m=False, spl_0p2m=0.0, failure="verified" if s else "stopped_elsewhere",
        goal_frames_seen=2, goal_reached=bool(s),
        path_length_m=3.0, d0_m=2.0, steps=10, stop_called=True, stop_kind="verified",
        loop_detections=0, loop_detections_true=0, loop_true_events=0, loop_events_detected=0,
        distractors=0, lookalike=False, data_hash="", git_commit=None, tree_clean=None,
        wall_time_s=0.1, versions={},
        recognition="detector", loops="off", loop_true_events_exploring=0,
        loop_events_detected_exploring=0, loop_detections_true_strict=0,
        loop_true_events_by_mode={},
        redundant_share_30=None, revisit_steps_exploring=None, area_seen_m2_at=None,
        new_area_per_m=None, coverage_curve_m2=None,
        loop_detections_previous=0, loop_detections_zero=0,
    )  # fmt: skip


def test_tables_command_writes_the_tables(tmp_path, capsys):
    for cfg in ("baseline", "term", "tslc", "full"):
        with RF.ResultWriter(tmp_path / f"{cfg}.jsonl") as w:
            for i in range(5):
                w.write(_line(cfg, i, i % 2 == 0))
    rc = cli.main(["tables", "--results", str(tmp_path), "--resamples", "100", "--print"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "Table II" in out and "reported by the paper" in out
    names = sorted(p.name for p in (tmp_path / "tables").iterdir())
    assert names[-9:] == ["table1.json", "table1.md", "table1.tex", "table2.json", "table2.md",
                          "table2.tex", "targets.json", "targets.md", "targets.tex"]  # fmt: skip
    assert "stops_loops.md" in names and "params.json" in names
    assert "table2_appendix.md" not in names  # no full-noguess run here
    assert cli.main(["tables", "--results", str(tmp_path), "--perception", "learned"]) == 2
    assert "holds no" in capsys.readouterr().err


def test_tables_command_fails_clearly_without_results(tmp_path, capsys):
    assert cli.main(["tables", "--results", str(tmp_path / "none")]) == 2
    assert "no <config>.jsonl" in capsys.readouterr().err
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "full.jsonl").write_text('{"schema":1,"config":"full"}\n')
    assert cli.main(["tables", "--results", str(tmp_path / "old")]) == 2
    assert "full.jsonl: line 1: field 'schema' is 1" in capsys.readouterr().err


def test_hm3d_fails_clearly_without_habitat(tmp_path, capsys):
    pytest.importorskip("t2nav.worlds.habitat")
    import importlib.util

    if importlib.util.find_spec("habitat_sim") is not None:
        pytest.skip("habitat-sim is installed here")
    rc = cli.main(["reproduce", "--fast", "--dataset", "hm3d", "--out", str(tmp_path)])
    assert rc == 2
    err = capsys.readouterr().err
    assert "habitat-sim" in err and "conda" in err
    rc = cli.main(["evaluate", "--split", "val", "--config", "full", "--dataset", "hm3d"])
    assert rc == 2


def test_evaluate_rejects_bad_config():
    with pytest.raises(SystemExit):
        cli.main(["evaluate", "--split", "ci", "--config", "nope"])


def test_reproduce_takes_set_overrides(tmp_path, capsys, monkeypatch):
    """``--set`` reaches the agent configuration of reproduce's jobs (a bad key fails early)."""
    from t2nav.evaluation.cli import reproduce

    seen = []
    real = reproduce.build_job

    def spy(*args, **kwargs):
        job = real(*args, **kwargs)
        seen.append(job.agent_config)
        raise ValueError("stop after the first job")

    args = ["--fast", "--limit", "1", "--out", str(tmp_path), "--perception", "oracle"]
    monkeypatch.setattr(reproduce, "build_job", spy)
    rc = reproduce.main(args + ["--set", "navigator.verify_score=0.7", "--set", "tslc.theta_w=3"])
    assert rc == 2 and "stop after the first job" in capsys.readouterr().err
    assert seen[0].navigator.verify_score == 0.7 and seen[0].tslc.theta_w == 3.0
    monkeypatch.undo()
    assert reproduce.main(args + ["--set", "tslc.thetaw=3"]) == 2
    err = capsys.readouterr().err
    assert "tslc.thetaw=3: unknown key" in err and "tslc.theta_w" in err
