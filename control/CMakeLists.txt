# The control application (SPEC 5, the paper's section 6): the mission, the pose
# sensor, the measured state, the outer loop, the vehicle, the predictors, the
# experiment and its runner (split over MPI ranks, SPEC 6.4), the predictor registry,
# the entry point that runs and writes one experiment (application.h), the statistics, the
# cost and the summary.  Above simulation and parallel, below studies: `quadmr study
# control` (studies/control.cc) reads its [control] table and writes its files.
file(GLOB QUADMR_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
quadmr_layer(quadmr_control FOLDER control
  SOURCES ${QUADMR_CONTROL_SOURCES}
  DEPENDS quadmr_simulation quadmr_parallel quadmr_output
  EXTERNAL nlohmann_json::nlohmann_json fmt::fmt)
