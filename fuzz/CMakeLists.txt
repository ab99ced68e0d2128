# libFuzzer on the config path (fuzz/config_fuzzer.cc); built and run by fuzz/run.sh.
add_executable(config_fuzzer config_fuzzer.cc)
target_compile_options(config_fuzzer PRIVATE ${QUADMR_WARNINGS})
target_link_libraries(config_fuzzer PRIVATE quadmr_simulation)
target_link_options(config_fuzzer PRIVATE -fsanitize=fuzzer)
set_target_properties(config_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
