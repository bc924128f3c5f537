# Stage timing for ./test.sh and .ci/run (sourced, not run). Usage:
#   stage NAME        starts stage NAME (ends the previous one); prints "=== NAME"
#   stage_skip NAME WHY   records a stage that did not run, and why (shown in the summary)
#   stages_done       ends the last stage
#   STAGE_BUDGET_MIN=N  (optional) the summary says whether the total stayed within N minutes
# On exit, the outermost script prints every stage's duration (nested scripts' stages
# indented under theirs) and the total; a stage still running when the script exits is
# marked FAILED. Works under `set -e`: stages are plain commands, not wrapped in `||`.

_STAGE_DEPTH=${T2NAV_STAGE_DEPTH:-0}
if [ "$_STAGE_DEPTH" -eq 0 ]; then
  T2NAV_STAGE_FILE=$(mktemp)
  export T2NAV_STAGE_FILE
fi
export T2NAV_STAGE_DEPTH=$((_STAGE_DEPTH + 1))
_STAGE_T0=$(date +%s)
_STAGE_NAME=""
_STAGE_START=0

_stage_record() {  # start depth seconds status name ('|' separates the fields)
  printf '%s|%s|%s|%s|%s\n' "$1" "$2" "$3" "${4//|//}" "${5//|//}" >> "$T2NAV_STAGE_FILE"
}

_stage_close() {  # status
  if [ -n "$_STAGE_NAME" ]; then
    _stage_record "$_STAGE_START" "$_STAGE_DEPTH" $(( $(date +%s) - _STAGE_START )) "$1" \
      "$_STAGE_NAME"
    _STAGE_NAME=""
  fi
}

stage() {
  _stage_close ok
  _STAGE_NAME=$1
  _STAGE_START=$(date +%s)
  echo "=== $1"
}

stage_skip() {
  _stage_close ok
  echo "=== $1: not run: $2"
  _stage_record "$(date +%s)" "$_STAGE_DEPTH" 0 "not run: $2" "$1"
}

stages_done() {
  _stage_close ok
}

_stages_summary() {
  local rc=$?
  _stage_close "FAILED (exit $rc)"
  if [ "$_STAGE_DEPTH" -eq 0 ]; then
    local total=$(( $(date +%s) - _STAGE_T0 ))
    echo
    echo "=== stage durations ($(basename "$0"))"
    printf '%-64s %8s %7s  %s\n' "stage" "seconds" "min" "status"
    sort -s -t'|' -k1,1n -k2,2n "$T2NAV_STAGE_FILE" | while IFS='|' read -r _ depth secs status name; do
      local indent
      indent=$(printf '%*s' $(( depth * 2 )) '')
      printf '%-64s %8s %7s  %s\n' "${indent}${name}" "$secs" \
        "$(awk -v s="$secs" 'BEGIN { printf "%.1f", s / 60 }')" "$status"
    done
    printf '%-64s %8s %7s  %s\n' "total" "$total" \
      "$(awk -v s="$total" 'BEGIN { printf "%.1f", s / 60 }')" \
      "$([ "$rc" -eq 0 ] && echo ok || echo "FAILED (exit $rc)")"
    if [ -n "${STAGE_BUDGET_MIN:-}" ]; then
      if [ "$total" -le $(( STAGE_BUDGET_MIN * 60 )) ]; then
        echo "within the budget of $STAGE_BUDGET_MIN min"
      else
        echo "WARNING: over the budget of $STAGE_BUDGET_MIN min by $(( total - STAGE_BUDGET_MIN * 60 )) s"
      fi
    fi
    rm -f "$T2NAV_STAGE_FILE"
  fi
  exit "$rc"
}
trap _stages_summary EXIT
