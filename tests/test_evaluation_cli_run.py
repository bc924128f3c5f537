"""``t2nav run``: argument errors, and one short ci episode (MiniWorld + torch)."""

from __future__ import annotations

import importlib.util
import json

import pytest

from t2nav.core.record import EpisodeRecord
from t2nav.evaluation.cli.run import main


def test_help_and_missing_episode(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    assert "--episode" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main([])  # --episode is required


def test_run_one_ci_episode(tmp_path, capsys):
    if importlib.util.find_spec("miniworld") is None:  # importing it here would pick a display
        pytest.skip("MiniWorld is not installed (pip install miniworld, or ./setup.sh)")
    pytest.importorskip("torch")
    from t2nav.worlds.episodes import load_split

    ep = load_split(None, "ci").episodes[0]
    out = tmp_path / "log.json"
    code = main(
        [
            "--split",
            "ci",
            "--episode",
            str(ep.episode_id),
            "--scene",
            str(ep.scene_id),
            "--config",
            "full",
            "--max-steps",
            "60",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    doc = json.loads(out.read_text())
    assert len(doc["positions"]) == len(doc["actions"]) + 1 <= 61
    assert "success_1m" in doc["metrics"] and "spl_1m" in doc["metrics"]
    assert doc["agent"]["config"]["use_term"] and doc["agent"]["config"]["use_tslc"]
    record = EpisodeRecord.from_dict(doc, source=str(out))
    assert len(record.agent.steps) == len(record.actions) == doc["timings"]["steps"]
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["config"] == "full"
    assert main(["--split", "ci", "--episode", "no-such-episode"]) == 2
