add_executable(quadmr main.cc child_process.cc)
target_compile_options(quadmr PRIVATE ${QUADMR_WARNINGS})
target_compile_definitions(quadmr PRIVATE QUADMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(quadmr PRIVATE quadmr_studies CLI11::CLI11)
# The binary lives at build/quadmr (SPEC 6.1 and the README use that path).
set_target_properties(quadmr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
if(QUADMR_MPI_TARGET)
  # The swarm over MPI ranks (simulate under mpirun, SPEC 6.4).
  target_link_libraries(quadmr PRIVATE quadmr_distributed)
  target_compile_definitions(quadmr PRIVATE QUADMR_HAVE_DISTRIBUTED=1)
endif()
