cmake_minimum_required(VERSION 3.22)
project(quadmr VERSION 0.1.0 DESCRIPTION "Multirate integration methods for quadrotor simulation"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QUADMR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUADMR_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(QUADMR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QUADMR_WERROR "Treat warnings as errors" OFF)
# The libFuzzer target on the config path (fuzz/; clang only; fuzz/run.sh sets it up).
option(QUADMR_FUZZ "Build the config fuzzer (clang, libFuzzer + ASan + UBSan)" OFF)
# The Python module quadmr (python/, SPEC 6.6; pybind11-dev). Off by default in the
# sanitizer build: a sanitized extension needs the ASan runtime preloaded into python3.
if(QUADMR_SANITIZE OR QUADMR_FUZZ)
  option(QUADMR_PYTHON "Build the Python module quadmr (pybind11)" OFF)
else()
  option(QUADMR_PYTHON "Build the Python module quadmr (pybind11)" ON)
endif()

# Warnings on, kept at zero.
set(QUADMR_WARNINGS -Wall -Wextra -Wpedantic)
if(QUADMR_WERROR)
  list(APPEND QUADMR_WARNINGS -Werror)
endif()
# The sanitizer and fuzzer builds' compile and link cost (cmake/QuadmrSanitizerBuild.cmake:
# line tables only), measured for issue 35.
include(cmake/QuadmrSanitizerBuild.cmake)
if(QUADMR_FUZZ)
  # Every library the fuzzer reaches is instrumented for coverage as well as checked.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  quadmr_sanitizer_build_cost()
endif()
if(QUADMR_SANITIZE)
  # -fno-sanitize-recover: a UBSan report ends the process (exit 1), so it fails the
  # test even without UBSAN_OPTIONS=halt_on_error=1.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  quadmr_sanitizer_build_cost()
  # GCC's instrumentation produces false -Wmaybe-uninitialized reports (GCC 12 on
  # libstdc++'s own <regex>: std::function in _NFA::_M_insert_subexpr_end), and GCC's
  # manual advises against -Werror with sanitizers for this reason.  The Release build
  # compiles the same sources with -Wmaybe-uninitialized and -Werror, so the check
  # stays; only the sanitizer build drops it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND QUADMR_WARNINGS -Wno-maybe-uninitialized)
  endif()
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
if(QUADMR_FUZZ)
  # toml++ header-only, so that its parser is compiled here, instrumented with the
  # rest (Debian's libtomlplusplus.so is not).
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  target_compile_definitions(tomlplusplus::tomlplusplus INTERFACE TOML_HEADER_ONLY=1)
else()
  find_package(tomlplusplus REQUIRED)
endif()
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(SUNDIALS 6 REQUIRED)
# Google Highway: the swarm's batched path (vector sin, cos, tanh; run-time dispatch).
find_package(hwy REQUIRED)
# MPI for studies split over ranks (SPEC 6.4); OpenMPI, as Debian's SUNDIALS uses.
option(QUADMR_MPI "Split studies over MPI ranks under mpirun (needs libopenmpi-dev)" ON)
set(QUADMR_MPI_TARGET "")
if(QUADMR_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(QUADMR_MPI_TARGET MPI::MPI_C)
  endif()
endif()

# The build's own description, written into every study's meta.json.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE QUADMR_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT QUADMR_GIT_HASH)
  set(QUADMR_GIT_HASH "unknown")
endif()
# A commit moves HEAD's ref (or HEAD itself when detached): re-configure then, so the
# hash in meta.json is the commit the binary was built from, not the first configure's.
execute_process(COMMAND git rev-parse --absolute-git-dir WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE _git_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git symbolic-ref -q HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE _git_ref OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
foreach(_f "${_git_dir}/HEAD" "${_git_dir}/${_git_ref}" "${_git_dir}/packed-refs")
  if(_git_dir AND EXISTS "${_f}" AND NOT IS_DIRECTORY "${_f}")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_f}")
  endif()
endforeach()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(QUADMR_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}")
if(QUADMR_SANITIZE)
  string(APPEND QUADMR_CXX_FLAGS " -fsanitize=address,undefined")
endif()

# The layers, bottom first; each folder is one library that links only the layers
# below it (cmake/QuadmrLayer.cmake), so an include that runs back fails the build:
#   core -> models, methods -> simulation -> evaluation, output -> studies -> cli
#   evaluation + output -> comparison (SPEC 3's rule: sweep, equal accuracy, bands) -> studies
#   evaluation + output -> analysis (linearisation, eigen analysis, amplification) -> studies
#   core -> parallel (MPI ranks, the split of a study's runs) -> output
#   simulation + parallel -> control (the control application of SPEC 5) -> studies
#   simulation + parallel -> distributed (the swarm over MPI ranks; with MPI only) -> cli
#                                            (bench: evaluation, output)
include(cmake/QuadmrLayer.cmake)
set(QUADMR_LAYERS core parallel models methods simulation evaluation output analysis comparison
                  control studies)
if(QUADMR_MPI_TARGET)
  list(APPEND QUADMR_LAYERS distributed)
endif()
foreach(layer ${QUADMR_LAYERS})
  add_subdirectory(${layer})
endforeach()
add_subdirectory(cli)
if(QUADMR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(QUADMR_FUZZ)
  add_subdirectory(fuzz)
endif()
if(QUADMR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADMR_PYTHON)
  add_subdirectory(python)
endif()

# Installation: the layer libraries with a CMake package config, so that a user's own
# program can find_package(quadmr), link quadmr::simulation (or quadmr::studies) and
# register a model or partition.
list(TRANSFORM QUADMR_LAYERS PREPEND quadmr_ OUTPUT_VARIABLE QUADMR_LAYER_TARGETS)
install(TARGETS ${QUADMR_LAYER_TARGETS} quadmr EXPORT quadmrTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${QUADMR_LAYERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/quadmr
        FILES_MATCHING PATTERN "*.h")
install(EXPORT quadmrTargets NAMESPACE quadmr:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadmr)
configure_package_config_file(cmake/quadmrConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/quadmrConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadmr)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/quadmrConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/quadmrConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/quadmrConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadmr)
