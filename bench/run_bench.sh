#!/usr/bin/env bash
# The benchmark suite of bench/README.md, in about a minute on an idle machine:
# builds quadmr_bench and quadmr if needed, runs every benchmark (Google Benchmark,
# 3 repetitions in random order, 0.1 s each), then the scipy peer, and writes
#   results/bench/bench.json        Google Benchmark JSON with the build context
#   results/bench/peers_scipy.json  scipy solve_ivp at matched accuracy
#   results/bench/component_bound.json  the component-bound table (also printed)
#   results/bench/native_comparison.csv native SUNDIALS examples beside quadmr (issue 36)
#
#   bench/run_bench.sh [extra quadmr_bench flags, e.g. --benchmark_filter=BM_Run]
# Environment: BUILD_DIR (default build), OUT_DIR (default results/bench),
# MIN_TIME (0.1), REPETITIONS (3), NATIVE_T (1: the native comparison's span),
# NATIVE_REPETITIONS (3).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
OUT_DIR="${OUT_DIR:-$ROOT/results/bench}"
MIN_TIME="${MIN_TIME:-0.1}"
REPETITIONS="${REPETITIONS:-3}"

if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
fi
build_type="$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$BUILD_DIR/CMakeCache.txt")"
if [[ "$build_type" != "Release" ]]; then
  echo "run_bench.sh: warning: $BUILD_DIR is a '$build_type' build; timings want Release" >&2
fi
cmake --build "$BUILD_DIR" -j"$(nproc)" --target quadmr_bench quadmr brusselator1d_native_probe \
  reaction_diffusion_mri_native_probe

mkdir -p "$OUT_DIR"
"$BUILD_DIR/quadmr_bench" \
  --benchmark_min_time="$MIN_TIME" \
  --benchmark_repetitions="$REPETITIONS" \
  --benchmark_enable_random_interleaving=true \
  --benchmark_display_aggregates_only=true \
  --benchmark_out="$OUT_DIR/bench.json" --benchmark_out_format=json \
  "$@"
# The component-bound table and the RK4-against-odeint ratio of issue 27 (from this
# run's min rows; also as JSON for the report).
/usr/bin/python3 "$ROOT/bench/component_bound.py" "$OUT_DIR/bench.json" \
  --json "$OUT_DIR/component_bound.json"
/usr/bin/python3 "$ROOT/bench/peers/scipy_peer.py" \
  --bench-json "$OUT_DIR/bench.json" --out "$OUT_DIR/peers_scipy.json" \
  --quadmr "$BUILD_DIR/quadmr"
# The per-call cost of a Python RHS against the C++ one (about 1 s), where the build
# has the Python module.
if grep -q '^QUADMR_PYTHON:BOOL=ON' "$BUILD_DIR/CMakeCache.txt"; then
  cmake --build "$BUILD_DIR" -j"$(nproc)" --target quadmr_python
  PYTHONPATH="$BUILD_DIR/python" /usr/bin/python3 "$ROOT/bench/python_overhead.py" \
    --json "$OUT_DIR/python_overhead.json"
fi
# Native SUNDIALS beside quadmr (issue 36's targets): the -dev package's
# ark_brusselator1D_imexmri (types 0, 2, 3) and ark_reaction_diffusion_mri against the
# same problems under arkode-mri, to t = 1, the least CPU time of 3 alternate runs each
# (about 20 CPU-s), printed and written as native_comparison.csv.
if [[ -f /usr/share/doc/libsundials-dev/examples/arkode/C_serial/ark_brusselator1D_imexmri.c ]]; then
  bash "$ROOT/bench/native_comparison.sh" "$BUILD_DIR" "$OUT_DIR/native_comparison.csv" \
    "${NATIVE_T:-1}" "${NATIVE_REPETITIONS:-3}"
else
  echo "run_bench.sh: libsundials-dev's examples not installed: no native comparison" >&2
fi
echo "run_bench.sh: wrote $OUT_DIR/bench.json, $OUT_DIR/component_bound.json, $OUT_DIR/peers_scipy.json and $OUT_DIR/native_comparison.csv"
