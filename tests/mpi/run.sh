#!/usr/bin/env bash
# A study split over MPI ranks (SPEC 6.4), as ctest runs it: tests/mpi/run.sh BUILD_DIR CASE
#   same-files   `study control --quick` under mpirun -np 2 writes the same files as
#                the serial run (report/compare_results.py: all but timing and
#                provenance), and meta.json records mpi_ranks = 2
#   rank-fails   a run that throws on rank 1 (QUADMR_FAIL_CONTROL_RUN=1) ends the whole
#                job with exit 1 and the run named, within a timeout: no hang
#   study-NAME   `study NAME --quick` (work-precision, stability, crossover, scale, and
#                the robustness seeds of table2 and speedup) split over 2 ranks writes
#                the serial run's files (compare_results: 0 differences); stability
#                also over 3 ranks (an uneven split, the same order)
#   split-fails  a work-precision point that throws on rank 1 fails the study as serially,
#                the run named, within a timeout
set -euo pipefail
build=$(cd "$1" && pwd)
case_name=$2
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# Root in CI and containers needs --allow-run-as-root; 2 ranks on any machine.
mpirun=(mpirun --allow-run-as-root --oversubscribe -np 2)

# `study NAME --quick` serially and over NP ranks: the same files but for timing.
same_study() {
  local name=$1 np=$2
  timeout 600 "$build/quadmr" study "$name" --quick --out "$out/serial" 2> "$out/serial.log" \
    || { cat "$out/serial.log"; exit 1; }
  timeout 600 mpirun --allow-run-as-root --oversubscribe -np "$np" "$build/quadmr" study "$name" \
    --quick --out "$out/mpi$np" 2> "$out/mpi.log" || { cat "$out/mpi.log"; exit 1; }
  /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/serial/$name" "$out/mpi$np/$name"
  grep -q "\"mpi_ranks\": $np" "$out/mpi$np/$name/meta.json"
  echo "mpi study-$name over $np ranks: ok"
}

# A point that throws (QUADMR_FAIL_WORK_PRECISION_RUN=1, on rank 1) fails the study:
# exit 1, the run named, meta.json marked failed, no hang.
split_fails() {
  local status=0
  QUADMR_FAIL_WORK_PRECISION_RUN=1 timeout 300 "${mpirun[@]}" -x QUADMR_FAIL_WORK_PRECISION_RUN \
    "$build/quadmr" study work-precision --quick --out "$out/mpi" > "$out/log" 2>&1 || status=$?
  cat "$out/log"
  [ "$status" -ne 124 ] || { echo "mpi split-fails: hung (timeout)"; exit 1; }
  [ "$status" -eq 1 ] || { echo "mpi split-fails: exit $status, expected 1"; exit 1; }
  grep -q "work-precision run 1 (on rank 1): injected failure" "$out/log"
  grep -q '"status": "failed"' "$out/mpi/work-precision/meta.json"
  echo "mpi split-fails: ok"
}

case "$case_name" in
  study-work-precision | study-crossover | study-scale | study-table2 | study-speedup)
    same_study "${case_name#study-}" 2
    ;;
  study-stability)
    same_study stability 2
    same_study stability 3
    ;;
  split-fails) split_fails ;;
  same-files)
    timeout 600 "$build/quadmr" study control --quick --out "$out/serial" 2> "$out/serial.log"
    timeout 600 "${mpirun[@]}" "$build/quadmr" study control --quick --out "$out/mpi" \
      2> "$out/mpi.log" || { cat "$out/mpi.log"; exit 1; }
    /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/serial" "$out/mpi"
    grep -q '"mpi_ranks": 2' "$out/mpi/control/meta.json"
    grep -q '"mpi_ranks": 1' "$out/serial/control/meta.json"
    # Progress and the closing line come from rank 0 only.
    [ "$(grep -c 'results in' "$out/mpi.log")" = 1 ] || { cat "$out/mpi.log"; exit 1; }
    echo "mpi same-files: ok"
    ;;
  rank-fails)
    status=0
    QUADMR_FAIL_CONTROL_RUN=1 timeout 300 "${mpirun[@]}" -x QUADMR_FAIL_CONTROL_RUN \
      "$build/quadmr" study control --quick --out "$out/mpi" > "$out/log" 2>&1 || status=$?
    cat "$out/log"
    [ "$status" -ne 124 ] || { echo "mpi rank-fails: hung (timeout)"; exit 1; }
    [ "$status" -ne 0 ] || { echo "mpi rank-fails: exit 0 despite the failed run"; exit 1; }
    grep -q "control run 1 (on rank 1): injected failure" "$out/log"
    grep -q '"status": "failed"' "$out/mpi/control/meta.json"
    echo "mpi rank-fails: ok (exit $status)"
    ;;
  *) echo "tests/mpi/run.sh: unknown case '$case_name' (valid: same-files, rank-fails, study-work-precision, study-stability, study-crossover, study-scale, study-table2, study-speedup, split-fails)" >&2; exit 2 ;;
esac
