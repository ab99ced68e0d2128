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
mkdir -p "$build"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
      -DCMAKE_CXX_COMPILER=clang++-14 -DQUADMR_FUZZ=ON -DQUADMR_BUILD_TESTS=OFF \
      -DQUADMR_BUILD_BENCH=OFF -DQUADMR_WERROR=ON > "$build/configure.log" \
  || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"${JOBS:-2}" --target config_fuzzer
mkdir -p "$build/corpus" "$build/findings"
# UBSan reports end the process (-fno-sanitize-recover), so libFuzzer counts them as
# crashes; halt_on_error makes ASan do the same for every report.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
"$build/config_fuzzer" "$build/corpus" fuzz/corpus -max_total_time="$seconds" -max_len=4096 \
    -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$build/findings/" -print_final_stats=1
