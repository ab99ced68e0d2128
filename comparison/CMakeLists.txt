# The comparison rule (SPEC 3) every study, advise and the Python module use: the
# sweep, the equal-accuracy rule, pareto fronts, crossover bands and their failures,
# Table 2's rule, the measured run and its references, the split of a study's runs
# over ranks, scenario variants, the kpr orders.  Beside the metrics and timing it
# builds on (evaluation/) and the CSV it writes (output/); below studies/.
file(GLOB QUADMR_COMPARISON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
quadmr_layer(quadmr_comparison FOLDER comparison
  SOURCES ${QUADMR_COMPARISON_SOURCES}
  DEPENDS quadmr_evaluation quadmr_output
  EXTERNAL nlohmann_json::nlohmann_json fmt::fmt)
