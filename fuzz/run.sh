#!/usr/bin/env bash
# Builds the config fuzzer (clang 14, libFuzzer + ASan + UBSan, toml++ header-only) in
# build-fuzz/ and runs it for SECONDS (default 120) from the seed corpus fuzz/corpus/
# (the repository's configs and the reproducers of issue 17).  Exit non-zero on any
# crash, leak, UB report, timeout or out-of-memory; the input that caused it is kept in
# build-fuzz/findings/.
#   bash fuzz/run.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-120}
build=build-fuzz
source scripts/stage-times.sh
source scripts/compiler-cache.sh
mkdir -p "$build"
# Configure output goes to a log (shown on failure); the build compiles only what
# config_fuzzer links (quadmr_simulation and the layers below it: 32 translation units).
configure() {
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
      -DCMAKE_CXX_COMPILER=clang++-14 -DQUADMR_FUZZ=ON -DQUADMR_BUILD_TESTS=OFF \
      -DQUADMR_BUILD_BENCH=OFF -DQUADMR_WERROR=ON > "$build/configure.log" \
    || { cat "$build/configure.log"; return 1; }
}
stage "configure (fuzzer)" configure
stage "build (fuzzer, clang)" cmake --build "$build" -j"${JOBS:-2}" --target config_fuzzer
mkdir -p "$build/corpus" "$build/findings"
# UBSan reports end the process (-fno-sanitize-recover), so libFuzzer counts them as
# crashes; halt_on_error makes ASan do the same for every report.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# libFuzzer prints a line per new input (thousands); they go to a log, and the console
# gets the seed, the finding (report, reproducer) or the final statistics.
log="$build/fuzz.log"
echo "fuzz: config_fuzzer for ${seconds} s, log in $log"
fuzz() {
  "$build/config_fuzzer" "$build/corpus" fuzz/corpus -max_total_time="$seconds" \
    -max_len=4096 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$build/findings/" \
    -print_final_stats=1 > "$log" 2>&1
}
if ! stage "fuzz (${seconds} s)" fuzz; then
  grep -m1 "INFO: Seed" "$log" || true
  grep -v -E "^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse|INITED)" "$log" | tail -n 80
  echo "fuzz: FAILED (reproduce: $build/config_fuzzer FILE with the crash- file above)"
  exit 1
fi
grep -m1 "INFO: Seed" "$log" || true
grep -E "^Done|^stat::" "$log"
echo "fuzz: passed"
