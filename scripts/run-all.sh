#!/usr/bin/env bash
# The README's main command: install the dependencies, build, run every study and
# the benchmarks, and write the report.
#   scripts/run-all.sh [--quick] [--results DIR] [--report DIR]
#   --quick: shorter sweeps and fewer repetitions (about 3 minutes; what CI smoke-tests)
set -euo pipefail
cd "$(dirname "$0")/.."

quick=""
results=results
report=report/out
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick="--quick" ;;
    --results) results="$2"; shift ;;
    --report) report="$2"; shift ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    *) echo "run-all.sh: unknown option '$1' (valid: --quick, --results DIR, --report DIR)" >&2; exit 2 ;;
  esac
  shift
done

case "$results" in /*) ;; *) results="$PWD/$results" ;; esac
start=$(date +%s)
stage_start=$start
stages=""
# Records how long the stage that just ended took, for the summary at the end.
stage_done() {
  local now; now=$(date +%s)
  stages="$stages  $1: $((now - stage_start)) s\n"
  stage_start=$now
}

bash scripts/install-deps.sh
source scripts/compiler-cache.sh
stage_done "install"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
# Only what the job runs; scripts/test.sh builds the tests into the same tree.
cmake --build build -j "$(nproc)" --target quadmr quadmr_bench
stage_done "build"

status=0
echo "== studies =="
build/quadmr study all --out "$results" $quick || status=1
stage_done "studies"
echo "== benchmarks =="
# --quick: one repetition at a short minimum time.
if [ -n "$quick" ]; then bench_env="MIN_TIME=0.02 REPETITIONS=1"; else bench_env=""; fi
env BUILD_DIR="$PWD/build" OUT_DIR="$results/bench" $bench_env bash bench/run_bench.sh || status=1
stage_done "benchmarks"
echo "== report =="
build/quadmr report --results "$results" --out "$report" || status=1
stage_done "report"

elapsed=$(( $(date +%s) - start ))
printf "run-all: stages\n%b" "$stages"
echo "run-all: finished in $((elapsed / 60)) min $((elapsed % 60)) s; results in $results/, report at $report/index.html"
[ "$status" = 0 ] || echo "run-all: some stages failed (see above); the report marks what is missing"
exit "$status"
