# One GoogleTest executable per tests/*_test.cc, so that each area builds and runs on
# its own; ctest runs them all.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB QUADMR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(source ${QUADMR_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${QUADMR_WARNINGS})
  target_compile_definitions(${name} PRIVATE
      QUADMR_CLI="$<TARGET_FILE:quadmr>" QUADMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Only tests that include a studies/ header link the studies library.
  file(STRINGS ${source} uses_studies REGEX "#include \"studies/")
  if(uses_studies)
    target_link_libraries(${name} PRIVATE quadmr_studies)
  endif()
  target_link_libraries(${name} PRIVATE quadmr_core GTest::gtest GTest::gtest_main)
  # Tests that run the CLI need it built first.
  file(STRINGS ${source} uses_cli REGEX "RunCli|QUADMR_CLI")
  if(uses_cli)
    add_dependencies(${name} quadmr)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# A user's program finds the installed package and registers a partition.
add_test(NAME InstalledPackage.UserProgramFindsItAndRegistersAPartition
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.sh ${PROJECT_BINARY_DIR})
set_tests_properties(InstalledPackage.UserProgramFindsItAndRegistersAPartition PROPERTIES
                     TIMEOUT 600 LABELS install)

# The report generator's own tests (Python, Debian's matplotlib).
add_test(NAME Report.PythonUnitTests
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/report -p "test_*.py")
set_tests_properties(Report.PythonUnitTests PROPERTIES TIMEOUT 600 LABELS python)
# The page in headless chromium at 1280 px: no broken image, no sideways scroll, no empty
# section.  Reported as skipped (not passed) when chromium is not installed.
add_test(NAME Report.BrowserCheck
         COMMAND /usr/bin/python3 -m unittest discover -v -s ${PROJECT_SOURCE_DIR}/report -p "check_browser.py")
set_tests_properties(Report.BrowserCheck PROPERTIES TIMEOUT 600 LABELS python
                     SKIP_REGULAR_EXPRESSION "skipped .chromium is not installed")
