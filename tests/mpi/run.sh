#!/usr/bin/env bash
# A study split over MPI ranks (SPEC 6.4), as ctest runs it: tests/mpi/run.sh BUILD_DIR CASE
#   same-files   `study control --quick` under mpirun -np 2 writes the same files as
#                the serial run (report/compare_results.py: all but timing and
#                provenance), and meta.json records mpi_ranks = 2
#   rank-fails   a run that throws on rank 1 (QUADMR_FAIL_CONTROL_RUN=1) ends the whole
#                job with exit 1 and the run named, within a timeout: no hang
set -euo pipefail
build=$(cd "$1" && pwd)
case_name=$2
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# Root in CI and containers needs --allow-run-as-root; 2 ranks on any machine.
mpirun=(mpirun --allow-run-as-root --oversubscribe -np 2)

case "$case_name" in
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
  *) echo "tests/mpi/run.sh: unknown case '$case_name' (valid: same-files, rank-fails)" >&2; exit 2 ;;
esac
