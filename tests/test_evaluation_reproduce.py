"""``t2nav reproduce --fast`` end to end on a few episodes of the ci split (real world + agent).

The oracle run uses the kit as it is. The learned path runs with the kit's detector when its
weights are here; the stand-in test runs a detector on RGB (:class:`SaturationDetector`, test
scaffolding, not a result) in the world the job builds for learned perception (no id pass), so
that the perception axis, the output layout and the tables are tested without the weights.
"""

from __future__ import annotations

import importlib.util
from dataclasses import replace

import numpy as np
import pytest

from t2nav.evaluation.runs import files as RF
from t2nav.evaluation.runs import lines as R

CONFIGS = ("baseline", "term", "tslc", "full", "full-noguess")


def _needs_sim():
    if importlib.util.find_spec("miniworld") is None:  # importing it needs headless pyglet
        pytest.skip("MiniWorld is not installed: pip install 't2nav[sim]'")
    pytest.importorskip("torch")
    pytest.importorskip("imageio")


def _check_run(run, perception, n):
    keys = None
    for cfg in CONFIGS:
        lines = RF.read_results(run / perception / f"{cfg}.jsonl")
        assert len(lines) == n and all(ln["config"] == cfg for ln in lines)
        assert {ln["perception"] for ln in lines} == {perception}
        assert all(ln["stop_called"] == (ln["stop_kind"] != "none") for ln in lines)
        k = [R.line_key(ln) for ln in lines]
        keys = keys or k
        assert k == keys  # same episodes, same order, for every configuration
    figs = sorted(p.name for p in (run / perception / "figures").iterdir())
    assert "fig6_frontiers.png" in figs and "fig7_trajectories.pdf" in figs
    assert any(name.endswith(".gif") for name in figs)


@pytest.mark.slow
def test_reproduce_fast_oracle_writes_lines_tables_and_figures(tmp_path, capsys):
    _needs_sim()
    from t2nav.evaluation.cli.reproduce import main

    args = ["--fast", "--limit", "2", "--workers", "1", "--out", str(tmp_path), "--no-progress",
            "--figure-episodes", "1", "--resamples", "200", "--perception", "oracle"]  # fmt: skip
    rc = main(args)
    assert rc == 0, capsys.readouterr().err
    run = tmp_path / "embedded_ci"
    _check_run(run, "oracle", 2)
    table2 = (run / "tables" / "table2.md").read_text()
    assert table2.count("| 2 |") == 4  # N = 2 in each of the four rows
    assert "N (oracle)" in table2 and "N (learned)" not in table2
    assert "printed 'w/o TeRM'" in table2
    assert (run / "tables" / "table1.tex").read_text().count("reported by the paper (HM3D)") == 9
    assert (run / "tables" / "stops_loops.md").read_text().count("| oracle |") == 5
    appendix = (run / "tables" / "table2_appendix.md").read_text()
    assert "| oracle | T²-Nav, final guesses off | 2 |" in appendix
    noguess = RF.read_results(run / "oracle" / "full-noguess.jsonl")
    assert all(ln["stop_kind"] != "final_guess" for ln in noguess)
    assert (run / "tables" / "targets.md").is_file()
    # rerunning resumes: nothing is recomputed, the lines stay byte-identical
    before = (run / "oracle" / "full.jsonl").read_bytes()
    assert main(args[:-2] + ["--perception", "oracle", "--no-figures"]) == 0
    assert (run / "oracle" / "full.jsonl").read_bytes() == before


class SaturationDetector:
    """Stand-in for a learned detector: saturated RGB blobs, one label (never ids)."""

    reads_ids = False

    def detect(self, rgb, depth, instance_ids):
        from scipy import ndimage

        assert instance_ids is None, "the world rendered an id pass for learned perception"
        x = np.asarray(rgb, dtype=np.int16)
        sat = (x.max(axis=2) - x.min(axis=2)) > 60
        lab, n = ndimage.label(sat)
        from t2nav.perception.types import Detection

        min_px = max(int(0.0015 * sat.size), 4)
        out = [lab == i for i in range(1, n + 1)]
        return [Detection(mask=m, label="object", score=0.5) for m in out if m.sum() >= min_px]


def fake_learned_agent(agent_config, world_config):
    """The real T2NavAgent with :class:`SaturationDetector` (its config says learned)."""
    from t2nav.agent.agent import T2NavAgent

    assert agent_config.detector.name == "learned"
    return T2NavAgent(agent_config, world_config, detector=SaturationDetector())


def _learned_is_available() -> bool:
    from t2nav.perception.learned.detector import DEFAULT_WEIGHTS

    return DEFAULT_WEIGHTS.is_file()


@pytest.mark.slow
def test_reproduce_fast_learned_path_with_a_stand_in_detector(tmp_path, capsys, monkeypatch):
    _needs_sim()
    from t2nav.evaluation.cli import reproduce as cli_reproduce

    real_build = cli_reproduce.build_job

    def build(config, *args, perception=None, **kwargs):
        job = real_build(config, *args, perception=perception, **kwargs)
        assert job.render_ids == (perception == "oracle")  # the world follows the perception
        if perception != "learned":
            return job
        return replace(job, agent_factory=fake_learned_agent)

    monkeypatch.setattr(cli_reproduce, "build_job", build)
    rc = cli_reproduce.main(["--fast", "--limit", "1", "--workers", "1", "--out", str(tmp_path),
                             "--no-progress", "--figure-episodes", "1", "--resamples", "100",
                             "--perception", "both", "--max-steps", "80"])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    run = tmp_path / "embedded_ci"
    _check_run(run, "learned", 1)
    _check_run(run, "oracle", 1)
    rows = (run / "tables" / "table2.md").read_text().splitlines()
    header = next(r for r in rows if r.startswith("| Configuration"))
    assert header.index("N (learned)") < header.index("N (oracle)")  # side by side


@pytest.mark.slow
def test_reproduce_fast_with_the_kits_learned_detector(tmp_path, capsys):
    _needs_sim()
    if not _learned_is_available():
        pytest.skip("learned perception needs the shipped detector weights")
    from t2nav.evaluation.cli.reproduce import main

    rc = main(
        [
            "--fast",
            "--limit",
            "1",
            "--workers",
            "1",
            "--out",
            str(tmp_path),
            "--no-progress",
            "--no-figures",
            "--resamples",
            "100",
        ]
    )  # default: learned
    assert rc == 0, capsys.readouterr().err
    for cfg in CONFIGS:
        lines = RF.read_results(tmp_path / "embedded_ci" / "learned" / f"{cfg}.jsonl")
        assert len(lines) == 1 and lines[0]["perception"] == "learned"
