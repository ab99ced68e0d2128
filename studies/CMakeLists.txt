# The studies of SPEC 4 (one file each) and their driver (catalog, commands, settings
# help); the comparison rule (comparison/), the linear analysis (analysis/) and the
# control application (control/) are layers of their own below it.
file(GLOB_RECURSE QUADMR_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
quadmr_layer(quadmr_studies FOLDER studies
  SOURCES ${QUADMR_STUDY_SOURCES}
  DEPENDS quadmr_comparison quadmr_analysis quadmr_evaluation quadmr_output quadmr_control
  EXTERNAL Boost::boost)
