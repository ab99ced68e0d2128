# The benchmark suite (issue 5, bench/README.md): build/quadmr_bench, Google Benchmark
# 1.7 (Debian's libbenchmark-dev), peers Boost.Odeint (header-only, Boost 1.74) and
# scipy (bench/peers/, run with /usr/bin/python3).
find_package(benchmark REQUIRED)

file(GLOB QUADMR_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
add_executable(quadmr_bench main.cc bench_common.cc unit_reporter.cc vector_math_isa.cc ${QUADMR_BENCH_SOURCES})
target_compile_options(quadmr_bench PRIVATE ${QUADMR_WARNINGS})
# The vector-maths comparison's SLEEF and libmvec calls need AVX2 / AVX-512 types in
# their one file; they run only where __builtin_cpu_supports finds those sets.
set_source_files_properties(vector_math_isa.cc PROPERTIES
                            COMPILE_OPTIONS "-mavx2;-mfma;-mavx512f;-mavx512dq")
find_library(QUADMR_SLEEF_LIBRARY sleef REQUIRED)
target_link_libraries(quadmr_bench PRIVATE ${QUADMR_SLEEF_LIBRARY} mvec)
quadmr_layer_include_dir(bench bench_include)
target_include_directories(quadmr_bench PRIVATE ${bench_include})
# quadmr_studies: the build description (studies/build_info.h) and the SPEC 3 metrics.
# The bench sits beside the studies, on the shared evaluation and output layers.
target_link_libraries(quadmr_bench PRIVATE quadmr_evaluation quadmr_output benchmark::benchmark
                      Boost::boost)
# build/quadmr_bench, beside build/quadmr (bench/run_bench.sh and the README use it).
set_target_properties(quadmr_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(QUADMR_BUILD_TESTS)
  # This directory is added before the top level enables testing; enable it here so
  # the smoke tests below register.
  enable_testing()
  find_package(GTest REQUIRED)
  # A tiny run of the whole suite: it runs, the JSON parses, every benchmark and its
  # counters are there, the counted work is what the schemes do.  No timing asserted.
  add_executable(bench_smoke_test bench_smoke_test.cc)
  target_compile_options(bench_smoke_test PRIVATE ${QUADMR_WARNINGS})
  target_compile_definitions(bench_smoke_test PRIVATE
      QUADMR_BENCH="$<TARGET_FILE:quadmr_bench>")
  target_link_libraries(bench_smoke_test PRIVATE quadmr_methods nlohmann_json::nlohmann_json
                        GTest::gtest GTest::gtest_main)
  add_dependencies(bench_smoke_test quadmr_bench)
  add_test(NAME bench_smoke COMMAND bench_smoke_test)
  set_tests_properties(bench_smoke PROPERTIES TIMEOUT 600)

  # The scipy peer: its Python port of the closed-loop RHS against `quadmr simulate`
  # to 1e-9, and a run with one repetition that writes its JSON.
  add_test(NAME bench_scipy_peer
           COMMAND /usr/bin/python3 -m unittest -v test_scipy_peer
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/peers)
  set_tests_properties(bench_scipy_peer PROPERTIES TIMEOUT 600
      ENVIRONMENT "QUADMR_CLI=$<TARGET_FILE:quadmr>;PYTHONDONTWRITEBYTECODE=1")

  # The swarm of SPEC 1.7 written again in numpy from the spec, against `quadmr
  # simulate` at N = 3 and N = 8 (rk4, h = 0.001, to 1e-9).
  add_test(NAME bench_swarm_peer
           COMMAND /usr/bin/python3 -m unittest -v test_swarm_peer
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/peers)
  set_tests_properties(bench_swarm_peer PROPERTIES TIMEOUT 600 LABELS python
      ENVIRONMENT "QUADMR_CLI=$<TARGET_FILE:quadmr>;PYTHONDONTWRITEBYTECODE=1")
endif()

# The native-SUNDIALS comparison of issue 36 (bench/native_comparison.sh, run by
# bench/run_bench.sh): SUNDIALS' ark_brusselator1D_imexmri written as a user's model
# with its split under arkode-mri (build/brusselator1d_native_probe), and
# ark_reaction_diffusion_mri so (build/reaction_diffusion_mri_native_probe).
add_executable(brusselator1d_native_probe probes/brusselator1d_native.cc)
target_compile_options(brusselator1d_native_probe PRIVATE ${QUADMR_WARNINGS})
target_include_directories(brusselator1d_native_probe PRIVATE ${bench_include})
target_link_libraries(brusselator1d_native_probe PRIVATE quadmr_methods)
set_target_properties(brusselator1d_native_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_executable(reaction_diffusion_mri_native_probe probes/reaction_diffusion_mri_native.cc)
target_compile_options(reaction_diffusion_mri_native_probe PRIVATE ${QUADMR_WARNINGS})
target_include_directories(reaction_diffusion_mri_native_probe PRIVATE ${bench_include})
target_link_libraries(reaction_diffusion_mri_native_probe PRIVATE quadmr_methods)
set_target_properties(reaction_diffusion_mri_native_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
