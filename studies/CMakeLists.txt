# The studies of SPEC 4 (one file or folder each) and what they share.
file(GLOB_RECURSE QUADMR_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
quadmr_layer(quadmr_studies FOLDER studies
  SOURCES ${QUADMR_STUDY_SOURCES}
  DEPENDS quadmr_evaluation quadmr_output
  EXTERNAL Boost::boost)
