#!/usr/bin/env bash
# Issue 36's brusselator1D comparison, side by side in one run (not part of the build):
# SUNDIALS' own ark_brusselator1D_imexmri.c from the -dev package's examples folder,
# with Tf = T, solve types 0 and 3 at hs = 0.001 (its band solvers), against the probe
# bench/probes/brusselator1d_native.cc (arkode-mri on the same split, dense / klu on the
# dense pattern / klu on the sparse split).  CPU seconds: user + sys of the native
# process, this thread's CPU time in the probe.
#   bench/probes/brusselator1d_native.sh BUILD_DIR [T]
set -euo pipefail
build="$(cd "$1" && pwd)"
T="${2:-0.1}"
src="$(cd "$(dirname "$0")/../.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
sed 's|realtype Tf = RCONST(10.0);|realtype Tf = RCONST(TF_VALUE);|' \
  /usr/share/doc/libsundials-dev/examples/arkode/C_serial/ark_brusselator1D_imexmri.c > native.c
gcc -O3 -DTF_VALUE="$T" -o native native.c -lsundials_arkode -lsundials_nvecserial \
  -lsundials_sunmatrixband -lsundials_sunlinsolband -lm
libs=$(find "$build" -name 'libquadmr_methods.a' -o -name 'libquadmr_core.a' | sort -r)
g++ -std=c++20 -O2 -DNDEBUG -I"$src" -I/usr/include/eigen3 -I/usr/include/suitesparse \
  "$src/bench/probes/brusselator1d_native.cc" $libs -lfmt -lsundials_arkode -lsundials_cvode \
  -lsundials_nvecserial -lsundials_sunlinsolklu -lsundials_sunlinsolspgmr \
  -lsundials_sunlinsoldense -lsundials_sunmatrixsparse -lsundials_sunmatrixdense -lklu -o probe
uptime
for type in 0 3; do
  /usr/bin/time -f "native type $type: user %U s + sys %S s" ./native "$type" 0.001 > "native$type.out"
  tail -n +1 "native$type.out" | grep -E "^ +$T" | head -1 | sed "s/^/native type $type row at t = $T: /" || true
done
./probe "$T" "${3:-all}"
uptime
