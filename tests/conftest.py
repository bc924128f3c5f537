"""Shared fixtures and options of the test suite.

Test scaffolding (the fake world, the scripted agent, the id-stripping world wrapper) lives in
``tests/fakes.py``, at module level so that ``spawn`` workers can unpickle it. Test modules
import it as ``fakes``: pytest puts ``tests/`` on ``sys.path`` (``pythonpath`` in
``pyproject.toml``), and worker processes inherit that path. A subprocess started with
``python -c`` does not: give it :func:`subprocess_env`.

Tiers (``./test.sh`` and DEVELOPING.md): tests marked ``slow`` or ``browser`` run only under
``./test.sh --full``. ``--no-skip MARK`` turns the skip of a test marked ``MARK`` into a
failure, so that a heavy check CI relies on cannot pass by skipping.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

TESTS_DIR = Path(__file__).resolve().parent


def pytest_addoption(parser):
    parser.addoption(
        "--no-skip",
        action="append",
        default=[],
        metavar="MARK",
        help="fail, instead of skipping, any test marked MARK that skips (repeatable)",
    )


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    required = [m for m in item.config.getoption("no_skip") if item.get_closest_marker(m)]
    if rep.skipped and required and not hasattr(rep, "wasxfail"):
        why = rep.longrepr[2] if isinstance(rep.longrepr, tuple) else str(rep.longrepr)
        rep.outcome = "failed"
        rep.longrepr = f"skipped, but --no-skip {' '.join(required)} requires it to run: {why}"


@pytest.fixture(scope="session")
def tests_dir() -> Path:
    """The ``tests/`` folder."""
    return TESTS_DIR


@pytest.fixture
def subprocess_env() -> dict:
    """``os.environ`` with ``tests/`` first on ``PYTHONPATH``, for child interpreters."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(TESTS_DIR), env.get("PYTHONPATH")) if p)
    return env
