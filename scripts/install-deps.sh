#!/usr/bin/env bash
# Installs every Debian package quadmr needs (build, tests, benchmarks, report).
# The README's commands and .ci/run both call this script; it is the only list of
# dependencies.  Packages already present are skipped; `apt-get update` runs only
# when something is missing.
set -euo pipefail

packages=(
  build-essential cmake git pkg-config
  ccache                   # compiler cache: the second build of the same sources reuses objects (scripts/compiler-cache.sh)
  libsundials-dev          # ARKODE (ERKStep, ARKStep, MRIStep), CVODE, SUNLinSol_KLU
  libopenmpi-dev openmpi-bin   # studies split over ranks under mpirun (SPEC 6.4)
  libsuitesparse-dev       # KLU behind SUNDIALS' sparse linear solver
  libeigen3-dev
  libhwy-dev               # Google Highway: the swarm's batched path (vector sin/cos/tanh, run-time dispatch)
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev
  time                     # /usr/bin/time: the native SUNDIALS examples' CPU time (bench/native_comparison.sh)
  libsleef-dev             # bench only: SLEEF in the vector-maths comparison (bench/README.md)
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  libboost-dev libboost-math-dev   # odeint peer, Student's t for the Welch test
  python3-matplotlib python3-numpy python3-scipy   # report/ and bench/peers/ only
  pybind11-dev python3-pybind11 python3-dev python3-pytest   # the Python module (python/)
  chromium                 # the report's browser check (tests: Report.BrowserCheck)
  clang-14 libclang-rt-14-dev   # fuzz/run.sh: libFuzzer, ASan, UBSan
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
