#!/usr/bin/env bash
# Provenance of the shipped results (data/results): recorded commits are in the history with a
# clean tree, a stratified sample (>= 8 episodes per configuration) reruns line for line, and
# the shipped tables regenerate byte for byte. This is the one copy of the rerun (./test.sh
# --full runs it; tests/test_evaluation_shipped.py checks only the cheap parts). Skips, exiting
# 0, only when no shipped results of the current result schema exist, and says why. A run it
# cannot read (a malformed line, a torn last line, a missing field) fails, naming file, line and
# field: it is never dropped into a skip.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
WORKERS=${WORKERS:-2}
if ! RUNS=$("$PY" -m t2nav.evaluation.cli.provenance list --root data/results); then
  echo "=== provenance: FAILED: data/results holds result files that cannot be read (above)"
  exit 1
fi
if [ -z "$RUNS" ]; then
  echo "=== provenance: skipped: no shipped results of the current schema in data/results" \
       "(reasons above)"
  exit 0
fi
for run in $RUNS; do
  echo "=== provenance check $run"
  "$PY" -m t2nav.evaluation.cli.provenance check --results "$run" --per-config 8 \
    --workers "$WORKERS"
done
