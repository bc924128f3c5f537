"""Runner bookkeeping on the fake world: fields, metrics, resume, crash safety, determinism."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest
from fakes import (
    FakeWorld,
    ScriptedAgent,
    fake_episodes,
    fake_job,
    scripted_run_episode,
)

from t2nav.evaluation.runs import files as RF
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.logs import read_log
from t2nav.evaluation.runs.runner import evaluate


def _det(lines):
    return [R.deterministic_view(ln) for ln in lines]


def test_line_fields_and_metrics_match_a_hand_replay(tmp_path):
    eps = fake_episodes(6)
    lines = evaluate(fake_job(str(tmp_path / "logs")), eps, tmp_path / "r.jsonl", progress=False)
    assert [ln["episode_id"] for ln in lines] == [e.episode_id for e in eps]
    for ep, ln in zip(eps, lines):
        assert list(ln) == list(R.FIELDS)
        # replay the episode by hand and recompute the metrics
        w = FakeWorld()
        out = scripted_run_episode(w, ep, ScriptedAgent(), seed=0)
        pos = out.positions
        path = float(np.sum(np.linalg.norm(np.diff(pos, axis=0), axis=1)))
        d0 = float(np.hypot(*(np.subtract(ep.start_position, ep.goal_position)[[0, 2]])))
        dist = w.geodesic_distance_to_goal()
        assert ln["steps"] == len(out.actions)
        assert ln["path_length_m"] == pytest.approx(path, abs=1e-6)
        assert ln["d0_m"] == pytest.approx(d0, abs=1e-6)
        assert ln["success_1m"] == (dist < 1.0)
        assert ln["success_0p1m"] == (dist < 0.1)
        expect_spl = (dist < 1.0) * d0 / max(d0, path)
        assert ln["spl_1m"] == pytest.approx(expect_spl, abs=1e-6)
        assert ln["loop_detections"] == len(out.agent.loop_detections)
        assert ln["perception"] == "oracle" and ln["schema"] == R.SCHEMA_VERSION
        assert ln["stop_kind"] == ("final_guess" if out.stopped else "none")  # no verification
        assert ln["lookalike"] == bool(ep.info.get("lookalike", False))
        assert 0 <= ln["loop_detections_true"] <= ln["loop_detections"]
        assert 0 <= ln["loop_events_detected"] <= ln["loop_true_events"]
        assert ln["config_hash"] == fake_job().config_hash
        assert ln["scene_id"] == ep.scene_id[: -len(".json")]
        log = read_log(tmp_path / "logs" / f"{ln['scene_id']}__{ep.episode_id}.json.gz")
        assert np.allclose(log.positions, pos, atol=1e-4)
        assert log.actions == out.actions
        assert (
            log.to_dict()["agent"]["loop_detections"] == out.to_dict()["agent"]["loop_detections"]
        )
    # the scripted agent stops short sometimes: 1.0 m and 0.1 m must differ somewhere
    assert sum(ln["success_1m"] for ln in lines) > sum(ln["success_0p1m"] for ln in lines)


def test_same_lines_whatever_the_number_of_workers(tmp_path):
    eps = fake_episodes(6)
    one = evaluate(fake_job(), eps, tmp_path / "w1.jsonl", workers=1, progress=False)
    two = evaluate(fake_job(), eps, tmp_path / "w2.jsonl", workers=2, progress=False)
    assert _det(one) == _det(two)
    again = evaluate(fake_job(), eps, tmp_path / "w1b.jsonl", workers=1, progress=False)
    assert _det(again) == _det(one)
    other_seed = evaluate(fake_job(seed=1), eps, tmp_path / "s1.jsonl", progress=False)
    assert _det(other_seed) != _det(one)


def test_resume_skips_finished_episodes(tmp_path):
    eps = fake_episodes(6)
    out = tmp_path / "r.jsonl"
    first = evaluate(fake_job(), eps[:3], out, progress=False)
    full = evaluate(fake_job(), eps, out, progress=False)
    assert full[:3] == first  # identical including wall time: not rerun
    ref = evaluate(fake_job(), eps, tmp_path / "ref.jsonl", progress=False)
    assert _det(full) == _det(ref)


def test_torn_last_line_is_dropped_on_resume(tmp_path):
    eps = fake_episodes(4)
    out = tmp_path / "r.jsonl"
    evaluate(fake_job(), eps[:2], out, progress=False)
    with open(out, "a") as fh:
        fh.write('{"schema":1,"episode_id":"2","sce')  # a crash mid-write
    assert len(RF.read_results(out)) == 2
    lines = evaluate(fake_job(), eps, out, progress=False)
    assert [ln["episode_id"] for ln in lines] == ["0", "1", "2", "3"]
    assert out.read_text().count("\n") == 4
    assert all(json.loads(t) for t in out.read_text().splitlines())


def test_other_configuration_in_file_is_refused(tmp_path):
    eps = fake_episodes(2)
    out = tmp_path / "r.jsonl"
    evaluate(fake_job(), eps, out, progress=False)
    job = fake_job()
    other = replace(job, agent_config=replace(job.agent_config, use_tslc=False))
    assert other.config_hash != job.config_hash
    with pytest.raises(ValueError, match="configuration hash"):
        evaluate(other, eps, out, progress=False)


def test_bad_arguments_raise(tmp_path):
    eps = fake_episodes(2)
    with pytest.raises(ValueError, match="workers"):
        evaluate(fake_job(), eps, tmp_path / "r.jsonl", workers=0)
    with pytest.raises(ValueError, match="backend"):
        evaluate(fake_job(), eps, tmp_path / "r.jsonl", backend="ray")
    with pytest.raises(ValueError, match="not unique"):
        evaluate(fake_job(), eps + eps[:1], tmp_path / "r.jsonl")


_CHILD = """
from fakes import fake_episodes, fake_job
from t2nav.evaluation.runs.runner import evaluate
evaluate(fake_job(step_sleep_s=0.01), fake_episodes({n}), {out!r}, workers={workers},
         progress=False)
"""


@pytest.mark.parametrize("workers", [1, 2])
def test_kill_mid_run_then_resume_equals_uninterrupted_run(tmp_path, workers, subprocess_env):
    n = 8
    out = tmp_path / "killed.jsonl"
    code = _CHILD.format(n=n, out=str(out), workers=workers)
    proc = subprocess.Popen(
        [sys.executable, "-c", code], start_new_session=True, env=subprocess_env
    )
    try:
        for _ in range(6000):  # wait (up to about a minute) for two finished episodes
            if len(RF.read_results(out)) >= 2 or proc.poll() is not None:
                break
            time.sleep(0.01)
        assert proc.poll() is None, "the child finished before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)  # the child and its spawn workers
        proc.wait()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    partial = RF.read_results(out)
    assert 2 <= len(partial) < n
    resumed = evaluate(fake_job(), fake_episodes(n), out, progress=False)
    ref = evaluate(fake_job(), fake_episodes(n), tmp_path / "ref.jsonl", progress=False)
    assert _det(resumed) == _det(ref)
    kept = {R.line_key(ln): ln for ln in resumed}
    for ln in partial:  # finished episodes were kept, not rerun
        assert kept[R.line_key(ln)] == ln


def test_dask_local_cluster_gives_the_same_lines(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    eps = fake_episodes(4)
    ref = evaluate(fake_job(), eps, tmp_path / "ref.jsonl", progress=False)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        got = evaluate(
            fake_job(), eps, tmp_path / "dask.jsonl", backend="dask", client=client, progress=False
        )
    assert _det(got) == _det(ref)


def test_real_agent_on_the_toy_world_is_deterministic_across_workers(tmp_path):
    """The real T2NavAgent and run_episode through the runner (toy ray-cast world)."""
    pytest.importorskip("torch")
    from fakes import toy_episodes, toy_world

    from t2nav.agent.config import AgentConfig
    from t2nav.evaluation.runs.job import EvalJob
    from t2nav.evaluation.runs.worlds import t2nav_agent
    from t2nav.worlds.config import WorldConfig

    job = EvalJob("full", AgentConfig(), WorldConfig(max_steps=120), "toy", 0, toy_world, {},
                  t2nav_agent)  # fmt: skip
    one = evaluate(job, toy_episodes(), tmp_path / "w1.jsonl", workers=1, progress=False)
    two = evaluate(job, toy_episodes(), tmp_path / "w2.jsonl", workers=2, progress=False)
    assert _det(one) == _det(two)
    assert all(ln["steps"] > 0 for ln in one)


def test_lines_from_changed_episode_data_are_refused(tmp_path):
    from t2nav.evaluation.runs.datasets import data_hashes, episode_key

    class _DS:
        def __init__(self, eps):
            self.episodes = eps

    eps = fake_episodes(3)
    hashes = data_hashes(_DS(eps))
    assert len(set(hashes.values())) == 3
    out = tmp_path / "r.jsonl"
    lines = evaluate(fake_job(), eps, out, data_hashes=hashes, progress=False)
    assert [ln["data_hash"] for ln in lines] == [hashes[episode_key(e)] for e in eps]
    moved = fake_episodes(3)
    moved[1].goal_position = (0.0, 0.0, 0.0)  # the split was regenerated
    new = data_hashes(_DS(moved))
    assert new[episode_key(moved[1])] != hashes[episode_key(eps[1])]
    with pytest.raises(ValueError, match="other episode or house data"):
        evaluate(fake_job(), moved, out, data_hashes=new, progress=False)


def test_dask_default_local_cluster_uses_processes(tmp_path):
    pytest.importorskip("dask.distributed")
    eps = fake_episodes(2)
    ref = evaluate(fake_job(), eps, tmp_path / "ref.jsonl", progress=False)
    got = evaluate(fake_job(), eps, tmp_path / "dask.jsonl", backend="dask", workers=1,
                   progress=False)  # fmt: skip
    assert _det(got) == _det(ref)


def _dict_episode(world, episode, agent, seed=0, callback=None):
    out = scripted_run_episode(world, episode, agent, seed, callback)
    return {"actions": out.actions, "positions": out.positions, "log": out.agent}


def test_an_episode_function_must_return_a_record(tmp_path):
    job = replace(fake_job(), episode_fn=_dict_episode)
    with pytest.raises(TypeError, match="EpisodeRecord"):
        evaluate(job, fake_episodes(1), tmp_path / "r.jsonl", progress=False)


def test_lines_record_the_commit_the_run_started_from(tmp_path):
    from t2nav.evaluation.runs.gitinfo import run_provenance

    prov = run_provenance([tmp_path])
    lines = evaluate(fake_job(), fake_episodes(2), tmp_path / "r.jsonl", progress=False)
    assert {ln["git_commit"] for ln in lines} == {prov.git_commit}
    assert {ln["tree_clean"] for ln in lines} == {prov.tree_clean}
    if prov.git_commit is not None:  # running from a git checkout
        assert len(prov.git_commit) == 40
    # a rerun at another commit differs only in the provenance fields
    other = R.dumps_line(lines[0] | {"git_commit": "0" * 40, "tree_clean": False})
    moved = __import__("json").loads(other)
    assert R.deterministic_view(moved, provenance=False) == R.deterministic_view(
        lines[0], provenance=False
    )
    assert R.deterministic_view(moved) != R.deterministic_view(lines[0])


def test_schema_1_files_are_refused_naming_file_field_and_value(tmp_path):
    out = tmp_path / "old.jsonl"
    lines = evaluate(fake_job(), fake_episodes(1), tmp_path / "r.jsonl", progress=False)
    out.write_text(R.dumps_line(lines[0] | {"schema": 1}) + "\n")
    with pytest.raises(ValueError, match=r"old.jsonl: line 1: field 'schema' is 1"):
        RF.read_results(out)
    with pytest.raises(ValueError, match="field 'schema' is 1"):
        evaluate(fake_job(), fake_episodes(1), out, progress=False)


def test_other_perception_in_file_is_refused(tmp_path):
    eps = fake_episodes(2)
    out = tmp_path / "r.jsonl"
    evaluate(fake_job(), eps, out, progress=False)
    job = fake_job()
    learned = replace(job, agent_config=job.agent_config.with_values({"detector.name": "learned"}))
    assert learned.perception == "learned" and not learned.render_ids  # one home: the agent's
    assert job.perception == "oracle" and job.render_ids
    assert learned.config_hash != fake_job().config_hash
    with pytest.raises(ValueError, match="configuration hash|perception"):
        evaluate(learned, eps, out, progress=False)
    with pytest.raises(ValueError, match="DetectorConfig.name must be one of"):
        replace(job, agent_config=job.agent_config.with_values({"detector.name": "sonar"}))
    with pytest.raises(ValueError, match="'render_ids' follows from the agent's perception"):
        replace(job, world_kwargs={"render_ids": False})


def test_the_world_gets_the_id_pass_of_the_perception(tmp_path):
    """The world factory receives ``render_ids`` derived from the agent's perception."""
    job = fake_job()
    assert job.make_world().render_ids is True
    learned = replace(job, agent_config=job.agent_config.with_values({"detector.name": "learned"}))
    world = learned.make_world()
    assert world.render_ids is False and world.reset(fake_episodes(1)[0]).instance_ids is None


def test_a_job_whose_agent_ignores_the_perception_axis_fails(tmp_path):
    job = fake_job()
    # the scripted agent logs "oracle" whatever its configuration says
    learned = replace(job, agent_config=job.agent_config.with_values({"detector.name": "learned"}))
    with pytest.raises(ValueError, match="agent's log says 'oracle'"):
        evaluate(learned, fake_episodes(1), tmp_path / "r.jsonl", progress=False)


def test_each_result_file_has_its_resolved_config_whose_hash_is_the_lines(tmp_path):
    pytest.importorskip("yaml")
    from dataclasses import replace as dc_replace

    from t2nav.core.overrides import apply_overrides
    from t2nav.evaluation.runs.resolved import config_path, hash_of, read_resolved

    job = fake_job()
    job = dc_replace(job, agent_config=apply_overrides(job.agent_config, {"tslc.theta_w": "3"}))
    out = tmp_path / "full.jsonl"
    lines = evaluate(job, fake_episodes(2), out, progress=False)
    path = config_path(out)
    assert path == tmp_path / "full.config.yaml" and path.is_file()
    doc = read_resolved(path)
    assert doc["agent"]["tslc"]["theta_w"] == 3.0 and doc["world"] == to_plain(job.world_config)
    assert {ln["config_hash"] for ln in lines} == {doc["config_hash"]} == {hash_of(doc)}
    doc["agent"]["tslc"]["theta_w"] = 2.0
    assert hash_of(doc) != lines[0]["config_hash"]


def to_plain(config):
    from t2nav.core.overrides import to_dict

    return to_dict(config)


def test_evaluate_set_names_an_unknown_key(capsys):
    from t2nav.evaluation.cli.evaluate import main

    rc = main(["--split", "ci", "--config", "full", "--set", "verify_scor=0.7", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "verify_scor=0.7: unknown key" in err and "verify_score" in err


def test_build_job_picks_the_world_by_registered_name():
    from t2nav.evaluation.runs.job import build_job
    from t2nav.evaluation.runs.worlds import minihouse_world, world_factory

    job = build_job("term", "embedded", "ci", perception="learned", agent_overrides={})
    assert job.world_factory is minihouse_world and job.perception == "learned"
    assert not job.render_ids and job.agent_config.use_term and not job.agent_config.use_tslc
    with pytest.raises(ValueError, match="world 'sonar' is not registered.*minihouse"):
        world_factory("sonar")
    with pytest.raises(ValueError, match="'toy' is registered but has no evaluation factory"):
        world_factory("toy")
    with pytest.raises(ValueError, match="choose the perception with --perception"):
        build_job(
            "full", "embedded", "ci", perception="oracle", agent_overrides={"detector.name": "x"}
        )
