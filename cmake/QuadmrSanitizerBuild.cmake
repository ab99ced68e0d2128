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
