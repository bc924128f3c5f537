"""Provenance fails, and never skips, on a run folder it cannot read; stale runs are left out."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fakes import fake_line

from t2nav.evaluation.cli import provenance as cli_provenance
from t2nav.evaluation.cli.provenance import UnreadableRuns, check_run, current_runs
from t2nav.evaluation.runs import lines as R

REPO = Path(__file__).resolve().parents[1]


def _line(i: int, cfg: str = "full") -> dict:
    return fake_line(
        episode_id=str(i),
        scene_id="h0",
        split="embedded/ci",
        config=cfg,
        config_hash="h_" + cfg,
        success_1m=True,
        spl_1m=0.5,
    )


def _write(path: Path, texts: list[str], tail: str = "") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(t + "\n" for t in texts) + tail, encoding="utf-8")
    return path


def _good_run(root: Path, name: str = "embedded_good") -> Path:
    for cfg in ("baseline", "full"):
        _write(
            root / name / "oracle" / f"{cfg}.jsonl", [R.dumps_line(_line(i, cfg)) for i in (0, 1)]
        )
    return root / name


def _broken(root: Path, how: str) -> Path:
    good = [R.dumps_line(_line(i)) for i in (0, 1, 2)]
    path = root / "embedded_bad" / "oracle" / "full.jsonl"
    if how == "json":
        return _write(path, [good[0], good[1][:-7], good[2]])
    if how == "field":
        line = _line(1)
        del line["spl_1m"]
        return _write(path, [good[0], R.dumps_line(line), good[2]])
    if how == "torn":
        return _write(path, good[:2], tail=good[2][:40])
    raise AssertionError(how)


@pytest.mark.parametrize(
    "how, says",
    [
        ("json", "line 2 is not valid JSON"),
        ("field", "line 2: field 'spl_1m' is missing"),
        ("torn", "line 3 has no newline"),
    ],
)
def test_list_fails_naming_file_line_and_field(tmp_path, capsys, how, says):
    _good_run(tmp_path)
    path = _broken(tmp_path, how)
    with pytest.raises(UnreadableRuns) as info:
        current_runs(tmp_path)
    assert len(info.value.problems) == 1 and info.value.problems[0].startswith(f"{path}: {says}")
    assert cli_provenance.main(["list", "--root", str(tmp_path)]) == 1
    out, err = capsys.readouterr()
    assert out == "" and f"unreadable: {path}: {says}" in err
    with pytest.raises(UnreadableRuns, match=says):
        check_run(path.parents[1], rerun=False)
    assert cli_provenance.main(["check", "--results", str(path.parents[1]), "--no-rerun"]) == 2


def test_mixed_configurations_and_schemas_fail_a_run_wholly_stale_is_left_out(tmp_path):
    run = _good_run(tmp_path)
    assert current_runs(tmp_path) == ([run], [])
    _write(tmp_path / "embedded_old" / "full.jsonl", ['{"schema":1,"episode_id":"0"}'])
    good, why = current_runs(tmp_path)
    assert good == [run] and len(why) == 1 and "field 'schema' is 1" in why[0]
    other = R.dumps_line(_line(5) | {"config_hash": "other"})
    with open(run / "oracle" / "full.jsonl", "a", encoding="utf-8") as fh:
        fh.write(other + "\n")
    with pytest.raises(UnreadableRuns, match="lines from 2 configurations"):
        current_runs(tmp_path)
    _write(run / "oracle" / "full.jsonl", [R.dumps_line(_line(0)), '{"schema":1}'])
    with pytest.raises(UnreadableRuns, match="field 'schema' has several values"):
        current_runs(tmp_path)


def test_ci_script_fails_instead_of_skipping(tmp_path):
    """.ci/provenance.sh itself, on a copy of the layout it expects (scripts, data/results)."""
    (tmp_path / ".ci").mkdir()
    shutil.copy(REPO / ".ci" / "provenance.sh", tmp_path / ".ci" / "provenance.sh")
    _broken(tmp_path / "data" / "results", "json")
    env = os.environ | {"PY": sys.executable, "PYTHONPATH": str(REPO)}
    res = subprocess.run(
        ["bash", str(tmp_path / ".ci" / "provenance.sh")],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 1, res.stdout + res.stderr
    assert "FAILED" in res.stdout and "skipped" not in res.stdout
    assert "full.jsonl: line 2 is not valid JSON" in res.stderr
    shutil.rmtree(tmp_path / "data" / "results" / "embedded_bad")
    _write(tmp_path / "data" / "results" / "embedded_old" / "full.jsonl", ['{"schema":1}'])
    res = subprocess.run(
        ["bash", str(tmp_path / ".ci" / "provenance.sh")],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 0 and "skipped" in res.stdout  # only a wholly stale run skips
