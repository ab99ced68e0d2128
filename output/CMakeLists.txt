# Shared output for studies and bench: tidy CSV, provenance (build, machine, config),
# and what the studies share (study_common.h: progress on stderr, a study's settings
# table and its resolved values for meta.json, the partitions a study covers).
configure_file(build_info.h.in ${PROJECT_BINARY_DIR}/generated/output/build_info.h @ONLY)
quadmr_layer(quadmr_output FOLDER output
  SOURCES csv.cc provenance.cc result_file.cc study_common.cc
  DEPENDS quadmr_simulation quadmr_parallel
  EXTERNAL nlohmann_json::nlohmann_json)
target_include_directories(quadmr_output PRIVATE ${PROJECT_BINARY_DIR}/generated)
