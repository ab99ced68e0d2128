# The studies of SPEC 4 (one file or folder each) and what they share; the control
# study runs the control application (control/, a layer of its own).
file(GLOB_RECURSE QUADMR_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
quadmr_layer(quadmr_studies FOLDER studies
  SOURCES ${QUADMR_STUDY_SOURCES}
  DEPENDS quadmr_evaluation quadmr_output quadmr_control
  EXTERNAL Boost::boost)
