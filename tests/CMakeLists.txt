# The GoogleTest executables.  Per-file (the default): one executable per
# tests/*_test.cc, so that each area builds and runs on its own (`--target x_test`).
# Grouped (the sanitizer build's default, issue 35): the sources are linked into a few
# executables, because under ASan every test executable links every layer (about 100 MB
# each, 53 links and 5.5 GB of executables); ctest still lists and runs every test by
# its own name, with the same labels, timeouts and costs, so `ctest -R` and `-L` select
# the same tests in both.  Grouped executables: end_to_end_test alone (its cost and
# timeout), the contract group (contract, registry, check_model: named contract.*), each
# source that includes allocation_counter.h alone (it replaces the global operator new,
# one source per executable), and the rest in tests_group_<k>, at most
# QUADMR_TEST_GROUP_SIZE sources each, in the order of their names.
find_package(GTest REQUIRED)
include(GoogleTest)
if(QUADMR_SANITIZE)
  set(_default_test_executables grouped)
else()
  set(_default_test_executables per-file)
endif()
set(QUADMR_TEST_EXECUTABLES ${_default_test_executables} CACHE STRING
    "The test executables: per-file (one per tests/*_test.cc) or grouped (a few)")
set_property(CACHE QUADMR_TEST_EXECUTABLES PROPERTY STRINGS per-file grouped)
set(QUADMR_TEST_GROUP_SIZE 12 CACHE STRING "Sources per tests_group_<k> executable (grouped)")
if(NOT QUADMR_TEST_EXECUTABLES MATCHES "^(per-file|grouped)$")
  message(FATAL_ERROR "QUADMR_TEST_EXECUTABLES: unknown value '${QUADMR_TEST_EXECUTABLES}' (valid: per-file, grouped)")
endif()
if(NOT QUADMR_TEST_GROUP_SIZE MATCHES "^[1-9][0-9]*$")
  message(FATAL_ERROR "QUADMR_TEST_GROUP_SIZE: '${QUADMR_TEST_GROUP_SIZE}' is not a positive integer")
endif()

file(GLOB QUADMR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(SORT QUADMR_TEST_SOURCES)
# The executables and their sources: QUADMR_TEST_EXECUTABLE_NAMES, and for each name N
# the list _sources_N.
set(QUADMR_TEST_EXECUTABLE_NAMES "")
set(_group 0)
set(_in_group 0)
foreach(source ${QUADMR_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  # (a source that replaces operator new or malloc counts every allocation of its
  # process: its own executable)
  file(STRINGS ${source} _counts_allocations REGEX "#include \"allocation_counter.h\"|__libc_malloc")
  if(QUADMR_TEST_EXECUTABLES STREQUAL "per-file" OR name STREQUAL "end_to_end_test"
     OR _counts_allocations)
    set(executable ${name})
  elseif(name MATCHES "^(contract|registry|check_model)_test$")
    set(executable contract_tests)
  else()
    if(_in_group EQUAL 0)
      math(EXPR _group "${_group} + 1")
    endif()
    set(executable tests_group_${_group})
    math(EXPR _in_group "(${_in_group} + 1) % ${QUADMR_TEST_GROUP_SIZE}")
  endif()
  if(NOT executable IN_LIST QUADMR_TEST_EXECUTABLE_NAMES)
    list(APPEND QUADMR_TEST_EXECUTABLE_NAMES ${executable})
  endif()
  list(APPEND _sources_${executable} ${source})
endforeach()

set(QUADMR_TEST_BINARIES "")
foreach(name ${QUADMR_TEST_EXECUTABLE_NAMES})
  add_executable(${name} ${_sources_${name}})
  list(APPEND QUADMR_TEST_BINARIES $<TARGET_FILE:${name}>)
  target_compile_options(${name} PRIVATE ${QUADMR_WARNINGS})
  quadmr_sanitizer_test_options(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Tests sit above every layer.
  target_link_libraries(${name} PRIVATE quadmr_studies GTest::gtest GTest::gtest_main)
  # Tests that run the CLI need it built first.
  set(uses_cli "")
  foreach(source ${_sources_${name}})
    file(STRINGS ${source} _uses_cli REGEX "RunCli|CliPath")
    list(APPEND uses_cli ${_uses_cli})
  endforeach()
  if(uses_cli)
    add_dependencies(${name} quadmr)
  endif()
  # The paths a test needs (test_util.h: CliPath, SourceDir) come from the environment
  # ctest sets, not from -D definitions, so that a test's object holds no path of its
  # clone and ccache shares it between clones (issue 35).
  # (Two properties of one value each: a list value does not survive
  # gtest_discover_tests' PROPERTIES.)
  set(environment "QUADMR_CLI=$<TARGET_FILE:quadmr>" ENVIRONMENT_MODIFICATION
                  "QUADMR_SOURCE_DIR=set:${PROJECT_SOURCE_DIR}")
  set(properties TIMEOUT 600 ENVIRONMENT ${environment})
  # The end-to-end test runs every study's --quick form through the CLI: under ASan +
  # UBSan it took about 7.5 of its 10 min (issue 35), so the sanitizer build gives that
  # one test 20 min (its work is the same in both builds), and in both builds it starts
  # first (COST: ctest -j starts the costliest tests first), so that the other tests run
  # beside it instead of it running alone at the end of the pass.
  if(name STREQUAL "end_to_end_test")
    set(properties COST 1000000 TIMEOUT $<IF:$<BOOL:${QUADMR_SANITIZE}>,1200,600>
                   ENVIRONMENT ${environment})
  endif()
  # The contract checks of every integrator and model (and the registration checks):
  # named contract.* and labelled, so `ctest -L contract` or `-R contract` selects them.
  if(name MATCHES "^(contract|registry|check_model)_test$" OR name STREQUAL "contract_tests")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "contract."
                         PROPERTIES ${properties} LABELS contract)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  endif()
endforeach()

# Every parameterised case is listed by its own name and its parameter prints as text
# (a PrintTo), not as gtest's index and byte dump (issue 35).
add_test(NAME TestNames.EveryParameterisedCaseIsNamedAndPrintable
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/names/check.sh ${QUADMR_TEST_BINARIES})
set_tests_properties(TestNames.EveryParameterisedCaseIsNamedAndPrintable PROPERTIES TIMEOUT 120)

# A user's program finds the installed package and registers a partition.
add_test(NAME InstalledPackage.UserProgramRegistersAModelAndRunsAStudyOnIt
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.sh ${PROJECT_BINARY_DIR})
set_tests_properties(InstalledPackage.UserProgramRegistersAModelAndRunsAStudyOnIt PROPERTIES
                     TIMEOUT 600 LABELS install)

# The report generator's own tests (Python, Debian's matplotlib).
add_test(NAME Report.PythonUnitTests
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/report -p "test_*.py")
# QUADMR_CLI: test_signals.py also signals `quadmr report` (it forwards to the report).
set_tests_properties(Report.PythonUnitTests PROPERTIES TIMEOUT 600 LABELS python
                     ENVIRONMENT "QUADMR_CLI=$<TARGET_FILE:quadmr>")

# quadrotor-rotors (SPEC 1.6) against its independent numpy/scipy implementation
# (bench/peers/rotors_peer.py): trajectories to 1e-8, eigenvalues along the trajectory.
add_test(NAME RotorsPeer.QuadmrAgreesWithAnIndependentImplementationOfSpec16
         COMMAND /usr/bin/python3 -m unittest -v test_rotors_peer
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/bench/peers)
set_tests_properties(RotorsPeer.QuadmrAgreesWithAnIndependentImplementationOfSpec16 PROPERTIES
    TIMEOUT 600 LABELS python
    ENVIRONMENT "QUADMR_CLI=$<TARGET_FILE:quadmr>;PYTHONDONTWRITEBYTECODE=1")

# The layering check (cmake/QuadmrLayer.cmake): a library sees only the layers it links.
# Probes built on demand: one lower-layer file with a wrong include (must fail, naming
# the header) per boundary, and a control with a right include (must build).  The probe
# <layer>_include_<what>.cc builds against quadmr_<layer> alone.
# quadmr_layering_probe(<test> <probe> [<the header the build must fail on>])
function(quadmr_layering_probe test probe)
  add_library(layering_${probe} OBJECT EXCLUDE_FROM_ALL layering/${probe}.cc)
  string(REGEX MATCH "^[a-z]+" layer ${probe})
  target_link_libraries(layering_${probe} PRIVATE quadmr_${layer})
  add_test(NAME Layering.${test}
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target layering_${probe})
  if(ARGN)
    set_tests_properties(Layering.${test} PROPERTIES
                         PASS_REGULAR_EXPRESSION "${ARGN}: No such file or directory")
  endif()
  # The probes share the build tree: run them one at a time.
  set_tests_properties(Layering.${test} PROPERTIES
                       RESOURCE_LOCK layering_probes TIMEOUT 300 LABELS layering)
endfunction()
quadmr_layering_probe(ModelIncludingAMethodHeaderFailsTheBuild models_include_methods
                      methods/integrator.h)
quadmr_layering_probe(MethodIncludingASimulationHeaderFailsTheBuild methods_include_simulation
                      simulation/problem.h)
quadmr_layering_probe(ControlIncludingAStudiesHeaderFailsTheBuild control_include_studies
                      studies/study.h)
quadmr_layering_probe(ComparisonIncludingAStudiesHeaderFailsTheBuild comparison_include_studies
                      studies/study.h)
quadmr_layering_probe(AnalysisIncludingAStudiesHeaderFailsTheBuild analysis_include_studies
                      studies/study.h)
quadmr_layering_probe(EvaluationIncludingAComparisonHeaderFailsTheBuild
                      evaluation_include_comparison comparison/equal_accuracy.h)
quadmr_layering_probe(ModelIncludingACoreHeaderBuilds models_include_core)

# The page in headless chromium at 1280 px: no broken image, no sideways scroll, no empty
# section.  Reported as skipped (not passed) when chromium is not installed.
add_test(NAME Report.BrowserCheck
         COMMAND /usr/bin/python3 -m unittest discover -v -s ${PROJECT_SOURCE_DIR}/report -p "check_browser.py")
set_tests_properties(Report.BrowserCheck PROPERTIES TIMEOUT 600 LABELS python
                     SKIP_REGULAR_EXPRESSION "skipped .chromium is not installed")

# Studies split over MPI ranks (SPEC 6.4), where the build has MPI and mpirun exists.
find_program(QUADMR_MPIRUN mpirun)
if(QUADMR_MPI_TARGET AND QUADMR_MPIRUN)
  foreach(case same-files rank-fails)
    add_test(NAME Mpi.ControlStudy.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run.sh ${PROJECT_BINARY_DIR} ${case})
    set_tests_properties(Mpi.ControlStudy.${case} PROPERTIES TIMEOUT 900 LABELS mpi)
  endforeach()
  # The other studies' splits (parallel/split_runs.h): serial files = split files.
  foreach(case study-work-precision study-stability study-crossover study-scale study-table2
               study-speedup split-fails)
    add_test(NAME Mpi.Split.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run.sh ${PROJECT_BINARY_DIR} ${case})
    set_tests_properties(Mpi.Split.${case} PROPERTIES TIMEOUT 600 LABELS mpi)
  endforeach()
  # A signal to mpirun or to one rank ends every rank, "interrupted" (issue 26).
  add_test(NAME Mpi.Signal.interrupted
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run.sh ${PROJECT_BINARY_DIR} signal)
  set_tests_properties(Mpi.Signal.interrupted PROPERTIES TIMEOUT 300 LABELS mpi)
  # The distributed swarm against the serial one (SPEC 6.4): 12 pairs of short runs.
  add_test(NAME Mpi.Swarm.distributed
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run.sh ${PROJECT_BINARY_DIR} swarm)
  set_tests_properties(Mpi.Swarm.distributed PROPERTIES TIMEOUT 300 LABELS mpi)
  # Each rank builds only its block; batched rk4 on it equals the serial batched run
  # (issue 34 item 4): 64 vehicles on 2 and 3 ranks, the fleet and the rotors.
  add_test(NAME Mpi.Swarm.block
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run.sh ${PROJECT_BINARY_DIR} swarm-block)
  set_tests_properties(Mpi.Swarm.block PROPERTIES TIMEOUT 300 LABELS mpi)
  # scripts/weak-scaling.sh's CSV from the run record (issue 34 item 4): 64 vehicles per
  # rank, 2 rk4 steps on 1 and 2 ranks, the halo's bytes per step counted by the code.
  add_test(NAME Mpi.Swarm.weak-scaling
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run.sh ${PROJECT_BINARY_DIR} weak-scaling)
  set_tests_properties(Mpi.Swarm.weak-scaling PROPERTIES TIMEOUT 300 LABELS mpi)
endif()
