# Sourced by .ci/run and scripts/test.sh: `stage NAME COMMAND...` runs COMMAND as one
# named stage and prints its wall time and CPU time (user + sys of the processes it
# waited for), so a CI log tells where the time went (issue 35).  The outermost script
# that sources this file owns the record: it prints a summary of every stage (its own
# and those of the scripts it runs) when it exits, also after a failed stage (marked
# FAILED, the stages after it absent).
if [ -z "${QUADMR_STAGE_LOG:-}" ]; then
  QUADMR_STAGE_LOG=$(mktemp)
  export QUADMR_STAGE_LOG
  quadmr_stage_owner=1
  quadmr_stage_start=$(date +%s.%N)
else
  quadmr_stage_owner=0
fi

# The CPU seconds (user + sys) of this shell's waited-for children so far: `times` runs
# in this shell (in a $(...) subshell it would count the subshell's children), awk
# reads its second line into quadmr_cpu.
quadmr_mark_cpu() {
  times > "$QUADMR_STAGE_LOG.times"
  quadmr_cpu=$(awk 'NR == 2 { t = 0
    for (i = 1; i <= 2; ++i) { split($i, p, "m"); sub("s", "", p[2]); t += p[1] * 60 + p[2] }
    printf "%.1f", t }' "$QUADMR_STAGE_LOG.times")
}

stage() {
  local name=$1
  shift
  echo "== $name =="
  local start cpu0 rc=0
  start=$(date +%s.%N)
  quadmr_mark_cpu
  cpu0=$quadmr_cpu
  "$@" || rc=$?
  local wall cpu status=ok
  quadmr_mark_cpu
  wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.0f", b - a }')
  cpu=$(awk -v a="$cpu0" -v b="$quadmr_cpu" 'BEGIN { printf "%.0f", b - a }')
  [ "$rc" = 0 ] || status="FAILED (exit $rc)"
  printf '%s\t%s\t%s\t%s\n' "$name" "$wall" "$cpu" "$status" >> "$QUADMR_STAGE_LOG"
  echo "-- $name: ${wall} s wall, ${cpu} s CPU (user+sys), $status"
  return "$rc"
}

quadmr_stage_summary() {
  local rc=$?
  [ "$quadmr_stage_owner" = 1 ] || return "$rc"
  local total
  total=$(awk -v a="$quadmr_stage_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.0f", b - a }')
  echo "== stage times ($(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)) =="
  awk -F'\t' '{ printf "  %-34s %6d s wall %7d s CPU  %s\n", $1, $2, $3, $4 }' "$QUADMR_STAGE_LOG"
  printf '  %-34s %6d s wall (%.1f min)\n' "total" "$total" "$(awk -v t="$total" 'BEGIN { print t / 60 }')"
  rm -f "$QUADMR_STAGE_LOG" "$QUADMR_STAGE_LOG.times"
  return "$rc"
}
if [ "$quadmr_stage_owner" = 1 ]; then
  trap quadmr_stage_summary EXIT
fi
