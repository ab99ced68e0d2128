# The studies of SPEC 4 (one file or folder each) and what they share.
configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/studies/build_info.h @ONLY)
file(GLOB_RECURSE QUADMR_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(quadmr_studies STATIC ${QUADMR_STUDY_SOURCES})
target_compile_options(quadmr_studies PRIVATE ${QUADMR_WARNINGS})
target_include_directories(quadmr_studies PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(quadmr_studies PUBLIC quadmr_core nlohmann_json::nlohmann_json Boost::boost)
