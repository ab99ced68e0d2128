#!/usr/bin/env bash
# The README's test command (and what .ci/run runs): install the dependencies,
# configure and build with warnings as errors, run every test with ctest; with
# --sanitize, then the same tests in an AddressSanitizer + UndefinedBehaviorSanitizer
# build.  Each stage prints its wall and CPU time, and a summary closes the run.
#   scripts/test.sh [--sanitize]      (--sanitize: also the sanitizer pass)
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "test.sh: unknown option '$arg' (valid: --sanitize)" >&2; exit 2 ;;
  esac
done

source scripts/stage-times.sh
stage "install" bash scripts/install-deps.sh
source scripts/compiler-cache.sh
jobs=$(nproc)

# ctest over BUILD_DIR (further arguments to ctest), its output kept in
# BUILD_DIR/ctest.log; then the slowest tests, so a log shows where a pass's time goes
# and how close the slowest test is to its timeout.
run_ctest() {
  local dir=$1
  shift
  ctest --test-dir "$dir" --output-on-failure -j "$jobs" "$@" | tee "$dir/ctest.log"
}
slowest_tests() {
  echo "slowest tests in $1:"
  grep -E 'Test +#[0-9]+: .* sec$' "$1/ctest.log" | awk '{ print $(NF-1) "\t" $0 }' |
    sort -rn | head -n 8 | cut -f2- || true
}

stage "configure (Release)" cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DQUADMR_WERROR=ON
stage "build (Release, -Werror)" cmake --build build -j "$jobs"
stage "tests (Release)" run_ctest build
slowest_tests build

if [ "$sanitize" = 1 ]; then
  stage "configure (sanitizers)" cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DQUADMR_SANITIZE=ON -DQUADMR_WERROR=ON -DQUADMR_BUILD_BENCH=OFF
  stage "build (address + undefined sanitizers)" cmake --build build-asan -j "$jobs"
  # The report's Python tests and the install test (a consumer built without
  # sanitizers) exercise no sanitized code; they ran above. The Python module is not
  # built here (QUADMR_PYTHON is off with QUADMR_SANITIZE: a sanitized extension would
  # need the ASan runtime preloaded into python3); its tests ran above. The MPI tests ran above
  # too: OpenMPI's runtime keeps allocations to exit, which LeakSanitizer reports.
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  stage "tests (sanitizers)" run_ctest build-asan -LE "python|install|mpi"
  slowest_tests build-asan
fi
