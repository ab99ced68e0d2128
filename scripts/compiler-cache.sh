# Sourced by scripts/test.sh, scripts/run-all.sh and fuzz/run.sh after the install:
# compiles go through ccache (Debian's ccache, in scripts/install-deps.sh), so a second
# build of the same sources with the same flags (a clean clone after a first one, CI
# after a session's check) reuses the objects instead of compiling them again.  Paths are hashed relative to the repository root
# (CCACHE_BASEDIR), so two clones of the same commit share their objects.  CMake reads
# CMAKE_<LANG>_COMPILER_LAUNCHER from the environment when a build tree is first
# configured.  QUADMR_NO_CCACHE=1 turns it off (e.g. to time a cold build).
if [ "${QUADMR_NO_CCACHE:-0}" != 1 ] && command -v ccache > /dev/null 2>&1; then
  export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}
  export CMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER:-ccache}
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$(pwd -P)}
fi
