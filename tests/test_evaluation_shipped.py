"""The shipped runs in ``data/results``: strict checks when results of the current schema exist.

``data/results/<label>_<split>/<perception>/<config>.jsonl`` are the per-episode results of
``t2nav reproduce``. When run folders of the current result schema are shipped, each must:
hold Table II's four configurations and its appendix's (final guesses off) under both
perceptions on the same episodes, with consistent counts and a failure class on every line; name
a commit of this repository's history computed from a clean tree; and regenerate its tables
byte for byte, each table naming its split, counts, its lines' commit and its interval kind,
and ``params.json`` the clean commit and the command the tables were written by. The heavy
check, rerunning a stratified sample line for line, has one home: ``.ci/provenance.sh`` (run
by ``./test.sh --full`` and CI). Older shipped results
(schema 1, benchmark v1) are not checked: the tests skip and say so.
"""

from __future__ import annotations

import json

import pytest

from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.cli.provenance import current_runs
from t2nav.evaluation.metrics.failures import FAILURE_CLASSES, SUCCESSES
from t2nav.evaluation.reporting.paper_tables import check_tables
from t2nav.evaluation.reporting.table_format import latex_escape
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.folders import RUN_CONFIGS, load_perceptions
from t2nav.evaluation.runs.gitinfo import commit_known, is_ancestor
from t2nav.evaluation.runs.provenance import check_commits

ROOT = DATA_DIR / "results"
RUNS, WHY = current_runs(ROOT)

pytestmark = pytest.mark.skipif(
    not RUNS,
    reason=f"no shipped results of result schema {R.SCHEMA_VERSION} in {ROOT}: "
    + ("; ".join(WHY) or "nothing shipped"),
)


def test_no_stale_results_are_shipped_beside_current_ones():
    assert WHY == [], f"results of another schema (or empty) beside the current ones: {WHY}"


@pytest.mark.parametrize("run", RUNS, ids=lambda r: r.name)
def test_shipped_run_is_complete_and_consistent(run):
    runs = load_perceptions(run)
    assert set(runs) == {"learned", "oracle"}, f"{run}: ship the learned and the oracle run"
    keys = set()
    for perception, p_runs in runs.items():
        assert set(p_runs) == set(RUN_CONFIGS), (
            f"{run}/{perception}: Table II's four configurations and its appendix's"
        )
        for cfg, lines in p_runs.items():
            keys.add(tuple(R.line_key(ln) for ln in lines))
            for ln in lines:
                assert ln["stop_kind"] in ("verified", "final_guess", "none")
                assert ln["stop_called"] == (ln["stop_kind"] != "none")
                assert ln["failure"] in FAILURE_CLASSES
                assert (ln["failure"] in SUCCESSES) == bool(ln["success_1m"])
                if cfg == "full-noguess":
                    assert ln["stop_kind"] != "final_guess", "final guesses are off"
                assert 0 <= ln["loop_detections_true"] <= ln["loop_detections"]
                assert 0 <= ln["loop_events_detected"] <= ln["loop_true_events"]
                if cfg in ("baseline", "term"):
                    assert ln["loop_detections"] == 0, f"{cfg} has no TSLC"
    assert len(keys) == 1, f"{run}: the runs were made on different episodes"


@pytest.mark.parametrize("run", RUNS, ids=lambda r: r.name)
def test_shipped_lines_name_a_clean_commit_and_tables_regenerate(run):
    runs = load_perceptions(run)
    assert check_commits(runs) == []
    assert check_tables(run) == []


@pytest.mark.parametrize("run", RUNS, ids=lambda r: r.name)
def test_shipped_tables_say_where_they_come_from(run):
    tables = run / "tables"
    params = json.loads((tables / "params.json").read_text(encoding="utf-8"))
    commit = params["git_commit"]
    assert params["tree_clean"] is True, "shipped tables are written from a clean tree"
    assert commit_known(commit) and is_ancestor(commit), f"params.json: commit {commit!r}"
    assert params["command"][:2] in (["t2nav", "tables"], ["t2nav", "reproduce"])
    runs = load_perceptions(run)
    lines = [ln for p_runs in runs.values() for c in p_runs.values() for ln in c]
    splits = sorted({ln["split"] for ln in lines})
    commits = {ln["git_commit"] for ln in lines}
    names = sorted(p.stem for p in tables.glob("*.md"))
    assert len(names) >= 10, names
    for name in names:
        doc = json.loads((tables / f"{name}.json").read_text(encoding="utf-8"))
        prov = doc["provenance"]
        source = (tables / f"{name}.md").read_text(encoding="utf-8").splitlines()[2]
        assert source == prov["text"] and source.startswith(f"Source: {', '.join(splits)}, ")
        assert prov["split"] == splits and set(prov["git_commits"]) <= commits
        assert all(c in source for c in prov["git_commits"])
        assert f"{prov['episodes']} episodes in {prov['houses']} houses" in source
        assert latex_escape(prov["text"]) in (tables / f"{name}.tex").read_text(encoding="utf-8")
        kinds = [i["resamples"] for i in prov["intervals"]]
        if name in ("table2", "table2_appendix", "headroom", "module_effects"):
            assert "houses" in kinds, f"{name}: its Δ resamples houses"
