"""The shipped runs in ``data/results``: strict checks when results of the current schema exist.

``data/results/<label>_<split>/<perception>/<config>.jsonl`` are the per-episode results of
``t2nav reproduce``. When run folders of the current result schema are shipped, each must:
hold Table II's four configurations and its appendix's (final guesses off) under both
perceptions on the same episodes, with consistent counts and a failure class on every line; name
a commit of this repository's history computed from a clean tree; and regenerate
its tables byte for byte. The heavy check, rerunning a stratified sample line for line, has
one home: ``.ci/provenance.sh`` (run by ``./test.sh --full`` and CI). Older shipped results
(schema 1, benchmark v1) are not checked: the tests skip and say so.
"""

from __future__ import annotations

import pytest

from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.cli.provenance import current_runs
from t2nav.evaluation.metrics.failures import FAILURE_CLASSES, SUCCESSES
from t2nav.evaluation.reporting.paper_tables import check_tables
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.folders import RUN_CONFIGS, load_perceptions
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
