# quadmr_sanitizer_build_cost(): what keeps the sanitizer build (QUADMR_SANITIZE) and the
# fuzzer build (QUADMR_FUZZ) cheap to compile and link, without losing what a report
# needs (issue 35: `.ci/run` compiles every source twice plus the fuzzer's libraries,
# and the cold sanitizer build was the largest stage).
#
# - -g1, after the build type's -g (the last -g level wins): line tables, function
#   names and inlined frames, no description of variables or types.  An ASan or UBSan
#   report keeps every frame with function and file:line, inlined frames included (as
#   with -g); a debugger shows no locals.  Measured on a sample of the heaviest
#   translation units (README, "Tests and CI").
# Not the gold linker: it linked a probe (main + the built-in registry, ASan, -g) with
# about a third less CPU than GNU ld (2.2 s against 3.4 s), but with GCC 12's ASan
# runtime it printed about 120 "Cannot export local symbol '__asan_check_...'" warnings
# on a one-file program (none on the probe); not adopted before a full sanitizer build
# shows every link clean.
# QUADMR_SANITIZE_DEBUG_INFO=full keeps -g (for a debugger session on a sanitizer build).
set(QUADMR_SANITIZE_DEBUG_INFO "lines" CACHE STRING
    "Debug information in the sanitizer and fuzzer builds: lines (-g1) or full (the build type's)")
set_property(CACHE QUADMR_SANITIZE_DEBUG_INFO PROPERTY STRINGS lines full)
macro(quadmr_sanitizer_build_cost)
  if(QUADMR_SANITIZE_DEBUG_INFO STREQUAL "lines")
    add_compile_options(-g1)
  elseif(NOT QUADMR_SANITIZE_DEBUG_INFO STREQUAL "full")
    message(FATAL_ERROR "QUADMR_SANITIZE_DEBUG_INFO: unknown value '${QUADMR_SANITIZE_DEBUG_INFO}' (valid: lines, full)")
  endif()
endmacro()

# quadmr_sanitizer_test_options(<target>): the test executables' own sources in the
# sanitizer build at QUADMR_SANITIZE_TEST_OPTIMIZATION (default -O1; "" keeps the build
# type's -O2).  The tests' sources are about half of the sanitizer build's compile work
# (their objects: 336 of 636 MB) and their run time is mostly in the layers' code,
# which stays at -O2 (measured for issue 35: README, "Tests and CI").
set(QUADMR_SANITIZE_TEST_OPTIMIZATION "-O1" CACHE STRING
    "Optimisation of the test sources in the sanitizer build (-O1, or empty for the build type's)")
function(quadmr_sanitizer_test_options target)
  if(QUADMR_SANITIZE AND QUADMR_SANITIZE_TEST_OPTIMIZATION)
    if(NOT QUADMR_SANITIZE_TEST_OPTIMIZATION MATCHES "^-O[0-3gs]$")
      message(FATAL_ERROR "QUADMR_SANITIZE_TEST_OPTIMIZATION: '${QUADMR_SANITIZE_TEST_OPTIMIZATION}' is not an optimisation flag (valid: -O0, -O1, -O2, -O3, -Og, -Os, or empty)")
    endif()
    # After the build type's -O2 on the command line: the last -O wins.
    target_compile_options(${target} PRIVATE ${QUADMR_SANITIZE_TEST_OPTIMIZATION})
  endif()
endfunction()
