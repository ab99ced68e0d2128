#!/usr/bin/env bash
# The README's main command: install the dependencies, build, run every study and
# the benchmarks, and write the report.
#   scripts/run-all.sh [--quick] [--results DIR] [--report DIR]
#   --quick: shorter sweeps and fewer repetitions (about 3 minutes; what CI smoke-tests)
# The studies run on every core: under mpirun with one rank per core (SPEC 6.4: each
# study splits its independent runs over the ranks, rank 0 writes the files, each
# timing on the core that ran it) when mpirun is there and quadmr is built with MPI,
# else as one process.  QUADMR_RANKS=N sets the rank count (1: one process).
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
# Ranks for the studies: one per core unless QUADMR_RANKS says otherwise (checked
# before any work).
ranks=${QUADMR_RANKS:-$(nproc)}
case "$ranks" in ''|*[!0-9]*|0) echo "run-all.sh: QUADMR_RANKS must be a whole number >= 1 (got '$ranks')" >&2; exit 2 ;; esac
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
# One rank per core when mpirun is there and the binary links MPI (without MPI every
# rank would run the whole study and write the same files).  Root (CI, containers)
# needs --allow-run-as-root; --oversubscribe: OpenMPI counts physical cores as slots,
# nproc counts what this process may use.  stdin from /dev/null: mpirun forwards its
# stdin to rank 0, and CI has none.
launch=(build/quadmr)
libs=$(ldd build/quadmr 2> /dev/null || true)
if [ "$ranks" -gt 1 ] && command -v mpirun > /dev/null && [[ $libs == *libmpi.so* ]]; then
  launch=(mpirun --allow-run-as-root --oversubscribe -np "$ranks" build/quadmr)
  how="$ranks MPI ranks (mpirun; $(nproc) cores)"
else
  how="1 process"
  if [ "$ranks" -gt 1 ]; then
    echo "run-all: no mpirun, or quadmr built without MPI: the studies run as one process"
    how="1 process (no mpirun)"
  fi
  ranks=1
fi
echo "== studies on $how =="
"${launch[@]}" study all --out "$results" $quick < /dev/null || status=1
stage_done "studies, $how"
echo "== benchmarks =="
# --quick: one repetition at a short minimum time.
# (and one run of each side of the native SUNDIALS comparison instead of 3)
if [ -n "$quick" ]; then bench_env="MIN_TIME=0.02 REPETITIONS=1 NATIVE_REPETITIONS=1"; else bench_env=""; fi
env BUILD_DIR="$PWD/build" OUT_DIR="$results/bench" $bench_env bash bench/run_bench.sh || status=1
stage_done "benchmarks"
echo "== report =="
build/quadmr report --results "$results" --out "$report" || status=1
stage_done "report"

elapsed=$(( $(date +%s) - start ))
printf "run-all: stages\n%b" "$stages"
echo "run-all: studies ran on $ranks rank(s); each study's meta.json records mpi_ranks"
echo "run-all: finished in $((elapsed / 60)) min $((elapsed % 60)) s; results in $results/, report at $report/index.html"
[ "$status" = 0 ] || echo "run-all: some stages failed (see above); the report marks what is missing"
exit "$status"
