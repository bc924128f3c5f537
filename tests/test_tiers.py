"""The test tiers' machinery: ``--no-skip`` (tests/conftest.py) and the stage table
(.ci/stages.sh) that ./test.sh and .ci/run print."""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _pytest_in(folder: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", *args],
        cwd=folder,
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.fixture
def marked_suite(tmp_path, tests_dir):
    shutil.copy(tests_dir / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "pytest.ini").write_text("[pytest]\nmarkers =\n    heavy: a heavy check\n")
    (tmp_path / "test_probe.py").write_text(
        textwrap.dedent(
            """
            import pytest

            @pytest.mark.heavy
            def test_heavy_but_skips():
                pytest.skip("prerequisite missing")

            @pytest.mark.skipif(True, reason="not marked heavy")
            def test_plain_skip():
                pass

            @pytest.mark.heavy
            @pytest.mark.xfail(reason="known")
            def test_heavy_xfail():
                assert False
            """
        )
    )
    return tmp_path


def test_no_skip_fails_a_marked_test_that_skips(marked_suite):
    plain = _pytest_in(marked_suite)
    assert plain.returncode == 0, plain.stdout
    assert "2 skipped, 1 xfailed" in plain.stdout
    strict = _pytest_in(marked_suite, "--no-skip", "heavy")
    assert strict.returncode == 1, strict.stdout
    assert "--no-skip heavy requires it to run" in strict.stdout
    assert "prerequisite missing" in strict.stdout
    assert "1 failed, 1 skipped, 1 xfailed" in strict.stdout  # the unmarked skip stays a skip


def _run_stages(tmp_path: Path, body: str) -> subprocess.CompletedProcess:
    script = tmp_path / "run.sh"
    script.write_text(
        f"#!/usr/bin/env bash\nset -euo pipefail\nsource {REPO / '.ci' / 'stages.sh'}\n{body}\n"
    )
    return subprocess.run(
        ["bash", str(script)],
        capture_output=True,
        text=True,
        timeout=60,
        env={"PATH": "/usr/bin:/bin"},
    )


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_stage_table_lists_every_stage_and_marks_the_failing_one(tmp_path):
    ok = _run_stages(tmp_path, 'stage "one"\ntrue\nstage_skip "two" "no interpreter"\nstages_done')
    assert ok.returncode == 0, ok.stderr
    rows = ok.stdout.split("=== stage durations")[1].splitlines()
    assert [r.split()[0] for r in rows[2:]] == ["one", "two", "total"]
    assert "not run: no interpreter" in rows[3] and rows[4].endswith("ok")
    bad = _run_stages(tmp_path, 'stage "one"\ntrue\nstage "two"\nfalse\nstage "three"\nstages_done')
    assert bad.returncode == 1
    table = bad.stdout.split("=== stage durations")[1]
    assert "two" in table and "FAILED (exit 1)" in table and "three" not in table
