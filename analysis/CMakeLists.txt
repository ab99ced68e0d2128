# The linear analysis every study, advise and the Python module use (SPEC 4.1, 4.2):
# the linearisation along the exact reference, the eigen (modal) analysis and the
# suggested partition, the multirate Euler schemes' amplification factors, the
# coupling of an additive split.  Above evaluation (the reference) and output (a
# study's settings table); beside comparison/, below studies/.
file(GLOB QUADMR_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
quadmr_layer(quadmr_analysis FOLDER analysis
  SOURCES ${QUADMR_ANALYSIS_SOURCES}
  DEPENDS quadmr_evaluation quadmr_output
  EXTERNAL fmt::fmt)
