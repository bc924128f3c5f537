#!/usr/bin/env bash
# The kit's tests, in two tiers. Exits non-zero on the first failing stage and prints each
# stage's duration at the end.
#
#   ./test.sh         the fast tier, the README's command (within 15 min on 2 cores): ruff,
#                     lint-imports, pytest tests/ without the tests marked slow or browser (two
#                     workers, pytest-xdist), every notebook under nbmake (T2NAV_FAST=1)
#   ./test.sh --full  CI's tier (.ci/run): ruff, lint-imports, all of pytest tests/ but the
#                     browser test (slow tests included; one that skips fails), the browser test
#                     (JupyterLab + chromium runs every notebook with T2NAV_FAST=1 and fails on
#                     an error or a stderr block: nbmake's check and more, so it replaces nbmake
#                     here; it must not skip), and .ci/provenance.sh (the shipped results'
#                     commits, stratified reruns and tables: the only copy of the rerun).
set -euo pipefail
cd "$(dirname "$0")"
FULL=0
case "${1:-}" in
  "") ;;
  --full) FULL=1 ;;
  -h | --help) sed -n '2,13p' "$0"; exit 0 ;;
  *) echo "usage: ./test.sh [--full]" >&2; exit 2 ;;
esac
BIN=.venv/bin
export MPLBACKEND=Agg
[ "$FULL" -eq 1 ] || STAGE_BUDGET_MIN=15
# shellcheck source=.ci/stages.sh
source .ci/stages.sh
# -rs: every skip is listed with its reason. -n 2 --dist loadfile: two workers, each test module
# on one worker (module-scoped worlds and GL contexts stay in one process).
XDIST=(-n 2 --dist loadfile)

stage "ruff"
"$BIN/ruff" check .
"$BIN/ruff" format --check .
stage "lint-imports (layer contracts in pyproject.toml)"
"$BIN/lint-imports"
if [ "$FULL" -eq 0 ]; then
  stage "pytest tests/ -m 'not slow and not browser' (2 workers)"
  "$BIN/pytest" tests/ -q -p no:cacheprovider -rs "${XDIST[@]}" -m "not slow and not browser"
  stage "pytest --nbmake notebooks/ (T2NAV_FAST=1, 2 workers)"
  T2NAV_FAST=1 "$BIN/pytest" --nbmake --nbmake-timeout=900 notebooks/ -q -p no:cacheprovider \
    -n 2
else
  stage "pytest tests/ -m 'not browser' (2 workers; a slow test that skips fails)"
  "$BIN/pytest" tests/ -q -p no:cacheprovider -rs "${XDIST[@]}" -m "not browser" --no-skip slow
  stage "browser: JupyterLab + headless chromium runs every notebook (T2NAV_FAST=1)"
  "$BIN/pytest" tests/ -q -p no:cacheprovider -rs -m browser --no-skip browser
  stage "provenance of the shipped results (.ci/provenance.sh: commits, reruns, tables)"
  ./.ci/provenance.sh
fi
stages_done
