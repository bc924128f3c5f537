"""Provenance checks on small fake run folders: commits, reruns, tables; git state; shipping."""

from __future__ import annotations

import subprocess
import tempfile
from dataclasses import replace
from pathlib import Path

import pytest
from fakes import fake_episodes, fake_job

from t2nav.evaluation.cli import provenance as cli_provenance
from t2nav.evaluation.cli import reproduce as cli_reproduce
from t2nav.evaluation.cli.provenance import check_run
from t2nav.evaluation.reporting.paper_tables import write_tables
from t2nav.evaluation.runs import files as RF
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.datasets import episode_key
from t2nav.evaluation.runs.gitinfo import RunProvenance, commit_known, is_ancestor, run_provenance
from t2nav.evaluation.runs.provenance import strata, stratified_sample
from t2nav.evaluation.runs.runner import evaluate

CONFIGS = ("baseline", "term", "tslc", "full")
N = 10
HEAD = run_provenance().git_commit
needs_git = pytest.mark.skipif(HEAD is None, reason="the kit is not a git checkout here")


def fake_rerunner(perception, config, lines, workers):
    """Rerun the lines' fake episodes with the scripted agent (stands in for the real kit)."""
    by_key = {episode_key(e): e for e in fake_episodes(N)}
    with tempfile.TemporaryDirectory() as tmp:
        return evaluate(replace(fake_job(), config=config),
                        [by_key[R.line_key(ln)] for ln in lines], Path(tmp) / "r.jsonl",
                        workers=workers, progress=False,
                        provenance=RunProvenance(None, None))  # fmt: skip


def _run_dir(tmp_path) -> Path:
    run = tmp_path / "embedded_fake"
    prov = RunProvenance(HEAD, True)
    for cfg in CONFIGS:
        evaluate(replace(fake_job(), config=cfg), fake_episodes(N), run / "oracle" / f"{cfg}.jsonl",
                 progress=False, provenance=prov)  # fmt: skip
    write_tables(run, run / "tables", n_resamples=50)
    return run


def _edit(path: Path, i: int, **fields) -> None:
    lines = RF.read_results(path)
    lines[i] = lines[i] | fields
    path.write_text("".join(R.dumps_line(ln) + "\n" for ln in lines))


@needs_git
def test_an_intact_run_passes_all_three_checks(tmp_path):
    run = _run_dir(tmp_path)
    report = check_run(run, per_config=8, rerunner=fake_rerunner)
    assert report == {"commits": [], "tables": [], "reruns": []}


@needs_git
def test_a_wrong_commit_fails(tmp_path):
    run = _run_dir(tmp_path)
    _edit(run / "oracle" / "term.jsonl", 2, git_commit="f" * 40)
    _edit(run / "oracle" / "full.jsonl", 0, tree_clean=False)
    report = check_run(run, rerunner=fake_rerunner)
    assert len(report["commits"]) == 2
    assert "'git_commit' is 'ffff" in report["commits"][0] and "term.jsonl" in report["commits"][0]
    assert "'tree_clean' is False" in report["commits"][1]
    assert report["reruns"] == []  # provenance is not a result, but the tables' captions
    # name their lines' commits and trees: the shipped captions no longer match the lines
    assert report["tables"] and all("differs from the table" in p for p in report["tables"])


@needs_git
def test_a_changed_line_fails_its_rerun(tmp_path):
    run = _run_dir(tmp_path)
    _edit(run / "oracle" / "baseline.jsonl", 4, steps=999)
    report = check_run(run, per_config=N, rerunner=fake_rerunner)  # every episode rerun
    assert len(report["reruns"]) == 1
    assert "baseline.jsonl fake_a/4: field 'steps' is 999 shipped" in report["reruns"][0]


@needs_git
def test_a_changed_table_fails(tmp_path):
    run = _run_dir(tmp_path)
    t2 = run / "tables" / "table2.md"
    t2.write_text(t2.read_text().replace("| 10 |", "| 11 |", 1))
    (run / "tables" / "extra.md").write_text("hand-made\n")
    problems = check_run(run, rerunner=fake_rerunner, rerun=False)["tables"]
    assert any("table2.md: differs" in p for p in problems)
    assert any("extra.md: not regenerated" in p for p in problems)
    (run / "tables" / "params.json").unlink()
    assert "missing" in check_run(run, rerun=False)["tables"][0]


def _line(key, **f):
    base = {"scene_id": "s", "episode_id": key, "loop_detections": 0, "stop_kind": "verified",
            "lookalike": False, "success_1m": True}  # fmt: skip
    return base | f


def test_the_sample_takes_every_stratum_that_exists():
    keys = [str(i) for i in range(40)]
    base = [_line(k) for k in keys]
    term = [_line(k, success_1m=k not in ("7", "31")) for k in keys]  # TeRM changed two
    tslc = [_line(k, loop_detections=int(k in ("12", "13")), stop_kind="final_guess"
                  if k == "5" else "verified") for k in keys]  # fmt: skip
    runs = {"baseline": base, "term": term, "tslc": tslc}
    sample = stratified_sample(runs, per_config=8, seed=0)
    assert all(len(v) >= 8 for v in sample.values())
    assert {"s/7", "s/31"} <= set(sample["term"]) and {"s/7", "s/31"} <= set(sample["baseline"])
    assert {"s/12", "s/13", "s/5"} <= set(sample["tslc"])
    assert sample == stratified_sample(runs, per_config=8, seed=0)  # deterministic
    assert sample != stratified_sample(runs, per_config=8, seed=1)
    names = [name for name, ks, _ in strata(runs, "tslc") if ks]
    assert "TSLC fired" in names and "TeRM changed the outcome" in names


def _git(root, *args):
    subprocess.run(["git", "-C", str(root), *args], check=True, capture_output=True)


def test_git_state_of_a_repository(tmp_path):
    root = tmp_path / "repo"
    root.mkdir()
    _git(root, "init", "-q")
    (root / "a.py").write_text("x = 1\n")
    _git(root, "add", "a.py")
    _git(root, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "one")
    prov = run_provenance(root=root)
    assert prov.tree_clean is True and len(prov.git_commit) == 40
    assert commit_known(prov.git_commit, root) and is_ancestor(prov.git_commit, root=root)
    assert not commit_known("f" * 40, root)
    (root / "out" / "sub").mkdir(parents=True)
    (root / "out" / "sub" / "r.jsonl").write_text("{}\n")
    assert run_provenance(root=root).tree_clean is False  # untracked files count
    assert run_provenance([root / "out"], root=root).tree_clean is True  # the run's own output
    (root / "a.py").write_text("x = 2\n")
    dirty = run_provenance([root / "out"], root=root)
    assert dirty.tree_clean is False and dirty.dirty == ("a.py",)


def test_reproduce_refuses_to_ship_from_a_dirty_tree(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(cli_reproduce, "DATA_DIR", tmp_path / "data")
    dirty = RunProvenance("a" * 40, False, ("t2nav/agent/agent.py",))
    monkeypatch.setattr(cli_reproduce, "run_provenance", lambda exclude: dirty)
    with pytest.raises(ValueError, match="dirty tree .*t2nav/agent/agent.py"):
        cli_reproduce.shipping_provenance(tmp_path / "data" / "results" / "embedded_ci")
    rc = cli_reproduce.main(["--fast", "--out", str(tmp_path / "data" / "results"),
                             "--perception", "oracle", "--no-progress"])  # fmt: skip
    assert rc == 2 and "refusing to write into" in capsys.readouterr().err
    assert cli_reproduce.shipping_provenance(tmp_path / "results") == dirty  # not shipping
    monkeypatch.setattr(cli_reproduce, "run_provenance", lambda exclude: RunProvenance(None, None))
    with pytest.raises(ValueError, match="not a git checkout"):
        cli_reproduce.shipping_provenance(tmp_path / "data" / "results" / "x")


@needs_git
def test_the_command_line(tmp_path, capsys):
    run = _run_dir(tmp_path)
    assert cli_provenance.main(["check", "--results", str(run), "--no-rerun"]) == 0
    assert "commits: ok" in capsys.readouterr().out
    _edit(run / "oracle" / "tslc.jsonl", 1, git_commit=None)
    assert cli_provenance.main(["check", "--results", str(run), "--no-rerun"]) == 1
    assert "field 'git_commit' is None" in capsys.readouterr().out
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "full.jsonl").write_text('{"schema":1}\n')
    assert cli_provenance.main(["list", "--root", str(tmp_path)]) == 0
    out, err = capsys.readouterr()
    assert out.split() == [str(run)] and "field 'schema' is 1" in err
    assert cli_provenance.main(["check", "--results", str(tmp_path / "old")]) == 2


def test_reproduce_refuses_a_run_folder_of_the_older_flat_layout(tmp_path, capsys):
    run = tmp_path / "embedded_ci"
    run.mkdir()
    (run / "full.jsonl").write_text('{"schema":1}\n')
    rc = cli_reproduce.main(["--fast", "--out", str(tmp_path), "--perception", "oracle"])
    assert rc == 2 and "older flat layout (full.jsonl" in capsys.readouterr().err


def test_configs_writes_the_resolved_yaml_only_where_the_hash_is_reproduced(tmp_path):
    from t2nav.evaluation.cli.provenance import write_configs
    from t2nav.evaluation.runs.job import build_job

    run = tmp_path / "embedded_ci"
    for cfg, good in (("baseline", True), ("term", False)):
        job = build_job(cfg, "embedded", "ci", 0, perception="oracle")
        line = RF.read_results(_run_dir(tmp_path / cfg) / "oracle" / f"{cfg}.jsonl")[0]
        line = line | {"split": "embedded/ci", "config_hash": job.config_hash if good else "x"}
        with RF.ResultWriter(run / "oracle" / f"{cfg}.jsonl") as w:
            w.write(line)
    written, problems = write_configs(run)
    assert written == [run / "oracle" / "baseline.config.yaml"]
    assert len(problems) == 1 and "term.jsonl: field 'config_hash' is 'x'" in problems[0]
    text = written[0].read_text()
    assert 'config: "baseline"' in text and "use_term: false" in text
    assert cli_provenance.main(["configs", "--results", str(run)]) == 1
