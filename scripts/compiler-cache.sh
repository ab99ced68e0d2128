# Sourced by scripts/test.sh, scripts/run-all.sh and fuzz/run.sh after the install:
# compiles go through ccache (Debian's ccache, in scripts/install-deps.sh), so a second
# build of the same sources with the same flags (a clean clone after a first one, CI
# after a session's check) reuses the objects instead of compiling them again.  Paths are hashed relative to the repository
# root (CCACHE_BASEDIR) and the build directory is not hashed (CCACHE_NOHASHDIR), so two
# clones of the same commit share their objects, -g ones included.  CMake reads
# CMAKE_<LANG>_COMPILER_LAUNCHER from the environment when a build tree is first
# configured.  QUADMR_NO_CCACHE=1 turns it off (e.g. to time a cold build).
if [ "${QUADMR_NO_CCACHE:-0}" != 1 ] && command -v ccache > /dev/null 2>&1; then
  export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}
  export CMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER:-ccache}
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$(pwd -P)}
  # hash_dir = false: ccache hashes the working directory into the key of every -g
  # compile (the directory goes into the debug information), which would make the
  # sanitizer and fuzzer objects (debug information on) of one clone miss in another.  With it off they
  # are shared; an object's debug information then names the directory of the clone
  # that compiled it first (file:line in a report stays right, relative to the root).
  export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
fi
