#!/usr/bin/env bash
# Provenance of the shipped results (data/results): recorded commits are in the history with a
# clean tree, a stratified sample reruns line for line, and the shipped tables regenerate byte
# for byte. This is the one copy of the rerun (./test.sh --full runs it;
# tests/test_evaluation_shipped.py checks only the cheap parts). Skips, exiting 0, only when no
# shipped results of the current result schema exist, and says why. A run it cannot read (a
# malformed line, a torn last line, a missing field) fails, naming file, line and field: it is
# never dropped into a skip.
#
# Run folders (<perception>/<config>.jsonl, e.g. embedded_val): >= 8 episodes per configuration
# and perception (embedded_val: 10 files, 100 episodes). Study roots (spec/ and headline/, from
# t2nav study val): 2 episodes per file, and at least 8 per configuration kind (the module a
# file runs: baseline, TeRM, TSLC, both) and perception over the root, so a kind with only two
# files under a perception reruns 4 of each. On the pre-registered plan's 41 files that is
# 102 episodes: learned 7 baseline, 12 TeRM, 12 TSLC files x 2, the headline's 2 "both" x 4;
# oracle 4 kinds x 2 files x 4 (tests/test_evaluation_study_provenance.py checks the count).
# The check prints the count it reruns. Study reruns run in one process (STUDY_WORKERS=1):
# each file's 2-4 episodes would otherwise pay two worker start-ups (about 9 s per file measured
# on 2 busy cores, more than the second worker saves), while one process keeps its world across
# files. At the shipped lines' 0.0125 s per step (about 2.6 s for a mean episode of ~210 steps;
# unigoal's steps measured no slower than kit's) that is about 4-5 min on a quiet machine.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
WORKERS=${WORKERS:-2}
STUDY_PER_FILE=${STUDY_PER_FILE:-2}
STUDY_WORKERS=${STUDY_WORKERS:-1}
list() {
  "$PY" -m t2nav.evaluation.cli.provenance list --root data/results --kind "$1"
}
if ! RUNS=$(list runs) || ! STUDIES=$(list study); then
  echo "=== provenance: FAILED: data/results holds result files that cannot be read (above)"
  exit 1
fi
if [ -z "$RUNS" ] && [ -z "$STUDIES" ]; then
  echo "=== provenance: skipped: no shipped results of the current schema in data/results" \
       "(reasons above)"
  exit 0
fi
for run in $RUNS; do
  echo "=== provenance check $run"
  "$PY" -m t2nav.evaluation.cli.provenance check --results "$run" --per-config 8 \
    --workers "$WORKERS"
done
# The study's tables must have been written with the shipped train selection (its stage 1).
SELECTION=data/calibration/study_stage1.json
for study in $STUDIES; do
  echo "=== provenance check --study $study"
  if [ ! -f "$SELECTION" ]; then
    echo "=== provenance: FAILED: $study is shipped but $SELECTION (its train selection) is not"
    exit 1
  fi
  "$PY" -m t2nav.evaluation.cli.provenance check --study "$study" --selection "$SELECTION" \
    --per-config "$STUDY_PER_FILE" --per-kind 8 --workers "$STUDY_WORKERS"
done
