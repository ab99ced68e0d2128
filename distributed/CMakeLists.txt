# The swarm of SPEC 1.7 over MPI ranks (SPEC 6.4): vehicles in contiguous blocks on
# N_Vector_Parallel, the neighbours' positions exchanged in the RHS (halo).  Above
# simulation (the Swarm, the integrator options, the output grid) and parallel (the
# ranks); only cli uses it.  Built only where MPI was found.
quadmr_layer(quadmr_distributed FOLDER distributed
  SOURCES block_swarm.cc halo.cc local_swarm.cc steppers.cc distributed_swarm.cc
  DEPENDS quadmr_simulation quadmr_parallel
  EXTERNAL ${QUADMR_MPI_TARGET} SUNDIALS::nvecparallel_shared)
# The C API from C++: without the deprecated C++ bindings that mpi.h would pull in.
target_compile_definitions(quadmr_distributed PRIVATE OMPI_SKIP_MPICXX=1)
