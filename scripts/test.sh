#!/usr/bin/env bash
# The README's test command (and what .ci/run runs): install the dependencies,
# configure and build with warnings as errors, run every test with ctest; with
# --sanitize, then the same tests in an AddressSanitizer + UndefinedBehaviorSanitizer
# build.
#   scripts/test.sh [--sanitize]      (--sanitize: also the sanitizer pass)
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    *) echo "test.sh: unknown option '$arg' (valid: --sanitize)" >&2; exit 2 ;;
  esac
done

bash scripts/install-deps.sh
source scripts/compiler-cache.sh
jobs=$(nproc)

echo "== build (Release, -Werror) =="
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DQUADMR_WERROR=ON
cmake --build build -j "$jobs"
echo "== tests =="
ctest --test-dir build --output-on-failure -j "$jobs"

if [ "$sanitize" = 1 ]; then
  echo "== build (address + undefined sanitizers) =="
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQUADMR_SANITIZE=ON \
        -DQUADMR_WERROR=ON -DQUADMR_BUILD_BENCH=OFF
  cmake --build build-asan -j "$jobs"
  echo "== tests under sanitizers =="
  # The report's Python tests and the install test (a consumer built without
  # sanitizers) exercise no sanitized code; they ran above. The Python module is not
  # built here (QUADMR_PYTHON is off with QUADMR_SANITIZE: a sanitized extension would
  # need the ASan runtime preloaded into python3); its tests ran above. The MPI tests ran above
  # too: OpenMPI's runtime keeps allocations to exit, which LeakSanitizer reports.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE "python|install|mpi"
fi
