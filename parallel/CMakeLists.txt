# Where a process sits in an MPI job, and the gather of independent runs (SPEC 6.4).
# MPI (OpenMPI, Debian's libopenmpi-dev) when found; without it, one process.
quadmr_layer(quadmr_parallel FOLDER parallel
  SOURCES ranks.cc split_runs.cc
  DEPENDS quadmr_core
  EXTERNAL ${QUADMR_MPI_TARGET})
if(QUADMR_MPI_TARGET)
  # The C API from C++: without the deprecated C++ bindings that mpi.h would pull in.
  target_compile_definitions(quadmr_parallel PRIVATE QUADMR_HAVE_MPI=1 OMPI_SKIP_MPICXX=1)
endif()
