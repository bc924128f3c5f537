"""Provenance of a study root (spec/ and headline/): commits, reruns of each file from its
YAML, the study tables, ``provenance list``; and the rerun sample's sizes and strata by hand.

The root is built once by running two ci episodes (oracle perception, 40 steps) of three
files through the evaluation's runner; its lines record ``HEAD`` and a clean tree, as the
shipped lines do, so the commit check passes without committing anything. Study roots shipped
under ``data/results`` pass the cheap checks (commits, tables); their rerun is CI's.
"""

from __future__ import annotations

import importlib.util
import json
import shutil
from pathlib import Path
from types import SimpleNamespace

import pytest

from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.cli import provenance as cli_provenance
from t2nav.evaluation.cli.provenance import check_study_root
from t2nav.evaluation.reporting.study_tables import write_study_tables
from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs import files as RF
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.gitinfo import RunProvenance, run_provenance
from t2nav.evaluation.runs.job import build_job
from t2nav.evaluation.runs.readable import current_runs, current_studies
from t2nav.evaluation.runs.runner import evaluate
from t2nav.evaluation.runs.study_provenance import (
    SUB_ROOTS,
    file_sample,
    load_study_root,
    rerun_plan,
    sample_sizes,
)
from t2nav.evaluation.study import protocol as P
from t2nav.evaluation.study.val import ORDER, val_plan

HEAD = run_provenance().git_commit
needs_git = pytest.mark.skipif(HEAD is None, reason="the kit is not a git checkout here")
SHIPPED, _ = current_studies(DATA_DIR / "results")

#: (sub-root, explorer, file name, configuration, overrides) of the tiny study.
FILES = (
    ("spec", "unigoal", "baseline", "baseline", {}),
    ("spec", "unigoal", "term.view_evidence", "term", {"term.reading": "view_evidence"}),
    ("headline", "kit", "tslc", "tslc", {"tslc.mode": "segments"}),
)
SELECTION = {"term.reading": "view_evidence"}
TERM = "spec/oracle/unigoal/term.view_evidence.jsonl"


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    if importlib.util.find_spec("torch") is None:  # the Python 3.9 core suite has no torch
        pytest.skip("running ci episodes needs torch (the default crop encoder, Lite0)")
    root = tmp_path_factory.mktemp("study") / "study_ci"
    ds = datasets.load_dataset("embedded", "ci", None)
    for sub, explorer, name, config, over in FILES:
        over = {"navigator.explorer": explorer, **over}
        job = build_job(config, "embedded", "ci", 0, {"max_steps": 40}, over, perception="oracle")
        evaluate(
            job,
            ds.episodes[:2],
            root / sub / "oracle" / explorer / f"{name}.jsonl",
            progress=False,
            distractors=datasets.distractors_for("embedded", ds),
            data_hashes=datasets.data_hashes_for("embedded", ds),
            provenance=RunProvenance(HEAD, True),
        )
    spec = root / "spec"
    write_study_tables(spec, spec / "tables", SELECTION, 50, 0, None, RunProvenance(HEAD, True))
    return root


@pytest.fixture
def root(built, tmp_path) -> Path:
    return Path(shutil.copytree(built, tmp_path / "study_ci"))


def _edit(path: Path, i: int, **fields) -> None:
    lines = RF.read_results(path)
    lines[i] = {**lines[i], **fields}
    path.write_text("".join(R.dumps_line(ln) + "\n" for ln in lines))


@needs_git
def test_an_untouched_study_root_passes_all_three_checks(root):
    report = check_study_root(root, per_file=2, selection=SELECTION)
    assert report == {"commits": [], "tables": [], "reruns": []}
    study = load_study_root(root)
    assert {s: [f.name for f in files] for s, files in study.items()} == {
        "spec": ["baseline", "term.view_evidence"],
        "headline": ["tslc"],
    }
    # each file reruns as its YAML says: the term file runs view_evidence on unigoal
    term = study["spec"][1]
    assert (term.agent.term.reading, term.agent.navigator.explorer) == ("view_evidence", "unigoal")


@needs_git
def test_an_edited_line_fails_its_rerun_naming_the_file(root):
    line = RF.read_results(root / TERM)[1]
    _edit(root / TERM, 1, steps=999)
    report = check_study_root(root, per_file=2, per_kind=0)
    assert report["reruns"] == [
        f"{TERM} {R.line_key(line)}: field 'steps' is 999 shipped, {line['steps']!r} rerun"
    ]
    assert report["commits"] == []


@needs_git
def test_a_wrong_commit_names_the_file_and_episode(root):
    path = root / "headline" / "oracle" / "kit" / "tslc.jsonl"
    key = R.line_key(RF.read_results(path)[0])
    _edit(path, 0, git_commit="f" * 40)
    problems = check_study_root(root, rerun=False)["commits"]
    assert problems == [
        f"headline/oracle/kit/tslc.jsonl {key}: field 'git_commit' is '{'f' * 40}', not a commit"
        " in the history of HEAD"
    ]


@needs_git
def test_an_edited_table_or_another_selection_fails(root):
    table = root / "spec" / "tables" / "specification.md"
    table.write_text(table.read_text().replace("view_evidence", "frame_mean", 1))
    problems = check_study_root(root, rerun=False)["tables"]
    assert problems == [f"{table}: differs from the table regenerated from the lines"]
    other = {"term.reading": "twin_aware"}
    problems = check_study_root(root, rerun=False, selection=other)["tables"]
    assert len(problems) == 2 and problems[0].endswith(
        "differs from the table regenerated from the lines"
    )
    assert "field 'selection' is {'term.reading': 'view_evidence'}" in problems[1]


@needs_git
def test_the_command_line_and_its_exit_codes(root, tmp_path, capsys):
    main = cli_provenance.main
    assert main(["check", "--study", str(root), "--no-rerun"]) == 0
    out = capsys.readouterr().out
    assert f"tables: {root / 'spec' / 'tables'}" in out and "commits: ok" in out
    record = tmp_path / "selection.json"
    record.write_text(json.dumps({"chosen": {"term.reading": "twin_aware"}}))
    assert main(["check", "--study", str(root), "--no-rerun", "--selection", str(record)]) == 1
    assert "field 'selection'" in capsys.readouterr().out
    assert main(["check", "--results", str(root), "--selection", str(record)]) == 2
    (root / "spec" / "oracle" / "stray.jsonl").write_text("")
    assert main(["check", "--study", str(root), "--no-rerun"]) == 2
    assert "stray.jsonl" in capsys.readouterr().err
    assert main(["check", "--study", str(tmp_path)]) == 2  # neither sub-root


@needs_git
def test_list_gives_study_roots_beside_run_folders(root, capsys):
    parent = root.parent
    (parent / "old").mkdir()
    (parent / "old" / "full.jsonl").write_text('{"schema":1}\n')
    run = parent / "embedded_ci"  # a run folder of the current schema: <perception>/<config>
    (run / "oracle").mkdir(parents=True)
    shutil.copy(root / "spec" / "oracle" / "unigoal" / "baseline.jsonl", run / "oracle")
    assert current_runs(parent)[0] == [run] and current_studies(parent) == ([root], [])
    assert not any("study_ci" in why for why in current_runs(parent)[1])
    assert cli_provenance.main(["list", "--root", str(parent)]) == 0
    out, err = capsys.readouterr()
    assert out.split() == [str(run), str(root)] and "field 'schema' is 1" in err
    for kind, listed in (("runs", run), ("study", root)):
        assert cli_provenance.main(["list", "--root", str(parent), "--kind", kind]) == 0
        assert capsys.readouterr().out.split() == [str(listed)]
    path = root / TERM
    path.write_bytes(path.read_bytes()[:-5])  # a torn last line: an error, never a skip
    assert cli_provenance.main(["list", "--root", str(parent), "--kind", "study"]) == 1
    assert "term.view_evidence.jsonl: line 2 has no newline" in capsys.readouterr().err


def test_the_sub_roots_are_the_val_runs():
    assert set(SUB_ROOTS) == {r for r, _, _ in ORDER}


def _records():
    groups, inherited = {}, None
    for g in P.STAGE1:
        cands = P.candidates(g, inherited if P.STAGE1[g]["inherits"] else None)
        winner = 1 if len(cands) > 1 else 0  # frame_mean's "loose": today's reading is a row
        groups[g] = {"candidates": [{"overrides": o} for _, o in cands], "winner": winner}
        if g == "term.view_evidence":
            inherited = cands[winner][1]
    chosen = {
        "term": {"overrides": groups["term.view_evidence"]["candidates"][1]["overrides"]},
        "tslc": {"overrides": groups["tslc.redirect"]["candidates"][0]["overrides"]},
    }
    s2 = {f"{p}/{c}": 0.5 for p in ("learned", "oracle") for c in P.STAGE2["configs"]}
    return {"groups": groups, "chosen": chosen}, {"chosen": s2}


def test_the_ci_sample_of_the_val_plan_by_hand():
    module = {"baseline": "baseline", "term": "TeRM", "tslc": "TSLC", "full": "both"}
    plan = val_plan(*_records())
    files = [
        SimpleNamespace(module=module[r["config"]], perception=r["perception"], lines=[0] * 240)
        for r in plan
    ]
    assert len(files) == 41  # spec: unigoal 11, kit 14 (+ 3 switches); headline 16
    sizes = sample_sizes(files, per_file=2, per_kind=8)
    by = {}
    for f, n in zip(files, sizes):
        by.setdefault((f.module, f.perception), []).append(n)
    # learned: 7 baselines, 12 TeRM and 12 TSLC files take 2 each; the 2 files of "both"
    # and of every kind under oracle take ceil(8 / 2) = 4
    assert {k: (len(v), set(v)) for k, v in by.items()} == {
        ("baseline", "learned"): (7, {2}),
        ("TeRM", "learned"): (12, {2}),
        ("TSLC", "learned"): (12, {2}),
        ("both", "learned"): (2, {4}),
        **{(m, "oracle"): (2, {4}) for m in ("baseline", "TeRM", "TSLC", "both")},
    }
    assert sum(sizes) == 14 + 24 + 24 + 8 + 32 == 102  # .ci/provenance.sh states it
    assert sum(sample_sizes(files, per_file=3, per_kind=8)) == 21 + 36 + 36 + 8 + 32
    assert sample_sizes(files[:1], per_file=300) == [240]  # never more than the file holds
    with pytest.raises(ValueError, match="per_file"):
        sample_sizes(files, per_file=0)


def _ln(i, **f):
    base = {"scene_id": "s", "episode_id": str(i), "loop_detections": 0, "stop_kind": "verified",
            "lookalike": False, "success_1m": True}  # fmt: skip
    return {**base, **f}


def test_a_file_sample_takes_one_of_each_stratum_first():
    base = SimpleNamespace(module="baseline", lines=[_ln(i) for i in range(20)])
    tslc = [_ln(i, loop_detections=int(i == 13), success_1m=i != 6) for i in range(20)]
    f = SimpleNamespace(module="TSLC", lines=tslc)
    # n = 2: "TSLC fired" (13), then "TSLC changed the outcome" against the baseline (6)
    assert file_sample(f, 2, base, seed=0, tag="a") == ["s/6", "s/13"]
    # n = 3: every other stratum is drawn already (all stop "verified"; success and failure
    # hold 13 and 6), so the third is one of the rest at random
    got = file_sample(f, 3, base, seed=0, tag="a")
    assert len(got) == 3 and {"s/6", "s/13"} <= set(got)
    assert got == file_sample(f, 3, base, seed=0, tag="a")  # deterministic
    assert file_sample(f, 1, None, seed=0, tag="a") == ["s/13"]
    assert len(file_sample(f, 50, base)) == 20


def test_the_plan_of_a_root_follows_the_sizes(built):
    study = load_study_root(built)
    plan = rerun_plan(built, study, per_file=1, per_kind=0)
    assert {k: {n: len(v) for n, v in d.items()} for k, d in plan.items()} == {
        "spec/oracle/unigoal": {"baseline": 1, "term.view_evidence": 1},
        "headline/oracle/kit": {"tslc": 1},
    }
    # per_kind 2: each kind under oracle has one file here, so each reruns both its episodes
    plan = rerun_plan(built, study, per_file=1, per_kind=2)
    assert all(len(v) == 2 for d in plan.values() for v in d.values())


@pytest.mark.skipif(not SHIPPED, reason=f"no study root shipped in {DATA_DIR / 'results'} yet")
def test_shipped_study_roots_pass_the_cheap_checks():
    # the cheap parts only (commits, tables): the rerun's one copy is .ci/provenance.sh
    for study in SHIPPED:
        assert check_study_root(study, rerun=False) == {"commits": [], "tables": [], "reruns": []}
