#!/usr/bin/env bash
# cmake --install of the python component into a fresh prefix; /usr/bin/python3 then
# imports quadmr from there (outside the source and build trees) and runs a model.
# Also: Debian's python3 searches the install dir under /usr/local, the default prefix.
#   install_check.sh BUILD_DIR PYTHON_INSTALL_DIR (relative to the prefix)
set -euo pipefail
build="$1"
site="$2"
prefix="$(mktemp -d)"
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" --component python >/dev/null
cd "$prefix"
PYTHONPATH="$prefix/$site" /usr/bin/python3 - "$prefix" <<'PY'
import sys
import quadmr
assert quadmr.__file__.startswith(sys.argv[1]), quadmr.__file__
run = quadmr.simulate(model="linear2", integrator="rk4", t_final=1.0)
assert run.ok and run.y.shape == (101, 2), run
print("installed quadmr:", quadmr.__file__, "linear2 at t = 1:", run.y[-1])
PY
/usr/bin/python3 -c "import sys; p = '/usr/local/$site'; assert p in sys.path, (p, sys.path); print(p, 'is on sys.path')"
