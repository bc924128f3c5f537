"""``t2nav reproduce --fast`` end to end on a few episodes of the ci split (real world + agent).

The oracle run uses the kit as it is. The learned path runs with the kit's detector when its
weights, ``AgentConfig.perception`` and a world without id pass all exist here; otherwise it
runs with a stand-in detector on RGB (:class:`SaturationDetector`, test scaffolding, not a
result) in a world that renders no ids, so that the perception axis, the output layout and
the tables are tested whatever has landed.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from dataclasses import replace

import numpy as np
import pytest
from fakes import NoIdWorld

from t2nav.evaluation import result_files as RF
from t2nav.evaluation import results as R

CONFIGS = ("baseline", "term", "tslc", "full")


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
    from t2nav.evaluation.cli_reproduce import main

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
    assert (run / "tables" / "stops_loops.md").read_text().count("| oracle |") == 4
    # rerunning resumes: nothing is recomputed, the lines stay byte-identical
    before = (run / "oracle" / "full.jsonl").read_bytes()
    assert main(args[:-2] + ["--perception", "oracle", "--no-figures"]) == 0
    assert (run / "oracle" / "full.jsonl").read_bytes() == before


class SaturationDetector:
    """Stand-in for a learned detector: saturated RGB blobs, one label (never ids)."""

    def detect(self, rgb, depth, instance_ids):
        from scipy import ndimage

        assert instance_ids is None, "the world rendered an id pass for learned perception"
        x = np.asarray(rgb, dtype=np.int16)
        sat = (x.max(axis=2) - x.min(axis=2)) > 60
        lab, n = ndimage.label(sat)
        from t2nav.perception.detectors import Detection

        min_px = max(int(0.0015 * sat.size), 4)
        out = [lab == i for i in range(1, n + 1)]
        return [Detection(mask=m, label="object", score=0.5) for m in out if m.sum() >= min_px]


def fake_learned_agent(agent_config, world_config):
    """The real T2NavAgent with :class:`SaturationDetector`, logging learned perception."""
    from t2nav.agent.agent import T2NavAgent

    class _Agent(T2NavAgent):
        def episode_log(self):
            log = super().episode_log()
            log.perception = "learned"
            return log

    return _Agent(agent_config, world_config, detector=SaturationDetector())


def no_id_world(world_config, **kwargs):
    from t2nav.evaluation.factories import minihouse_world

    return NoIdWorld(minihouse_world(world_config, **kwargs))


def _learned_is_available() -> bool:
    from t2nav.agent.config import AgentConfig
    from t2nav.evaluation.factories import accepts_render_ids
    from t2nav.perception.learned.detector import DEFAULT_WEIGHTS
    from t2nav.worlds.minihouse import MiniHouseWorld

    has_axis = "perception" in {f.name for f in dataclasses.fields(AgentConfig)}
    return has_axis and accepts_render_ids(MiniHouseWorld) and DEFAULT_WEIGHTS.is_file()


@pytest.mark.slow
def test_reproduce_fast_learned_path_with_a_stand_in_detector(tmp_path, capsys, monkeypatch):
    _needs_sim()
    from t2nav.evaluation import cli_reproduce
    from t2nav.evaluation.factories import accepts_render_ids, minihouse_world
    from t2nav.worlds.minihouse import MiniHouseWorld

    real_build = cli_reproduce.jobs.build_job

    def build(config, *args, perception=None, **kwargs):
        job = real_build(config, *args, perception="oracle", **kwargs)
        if perception != "learned":
            return job
        agent_config = job.agent_config
        if hasattr(agent_config, "perception"):
            agent_config = replace(agent_config, perception="learned")
        if accepts_render_ids(MiniHouseWorld):
            world = (minihouse_world, {**job.world_kwargs, "render_ids": False})
        else:
            world = (no_id_world, job.world_kwargs)
        return replace(job, agent_config=agent_config, perception="learned",
                       world_factory=world[0], world_kwargs=world[1],
                       agent_factory=fake_learned_agent)  # fmt: skip

    monkeypatch.setattr(cli_reproduce.jobs, "build_job", build)
    rc = cli_reproduce.main(["--fast", "--limit", "1", "--workers", "1", "--out", str(tmp_path),
                             "--no-progress", "--figure-episodes", "1", "--resamples", "100",
                             "--perception", "both", "--max-steps", "80"])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    run = tmp_path / "embedded_ci"
    _check_run(run, "learned", 1)
    _check_run(run, "oracle", 1)
    header = (run / "tables" / "table2.md").read_text().splitlines()[2]
    assert header.index("N (learned)") < header.index("N (oracle)")  # side by side


@pytest.mark.slow
def test_reproduce_fast_with_the_kits_learned_detector(tmp_path, capsys):
    _needs_sim()
    if not _learned_is_available():
        pytest.skip(
            "learned perception needs AgentConfig.perception, MiniHouseWorld(render_ids="
            "False) and the shipped detector weights: not all are in this build"
        )
    from t2nav.evaluation.cli_reproduce import main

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
