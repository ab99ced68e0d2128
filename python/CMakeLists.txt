# The Python module quadmr (SPEC 6.6): pybind11 from Debian, Debian's /usr/bin/python3.
# The package is assembled in build/python/quadmr/ (the extension _core beside
# __init__.py), importable with PYTHONPATH=build/python, and installed into
# QUADMR_PYTHON_INSTALL_DIR under the prefix.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(QUADMR_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
# No LTO (pybind11's default when unset): the layers are not built with it either.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(quadmr_python MODULE module.cc python_model.cc control_binding.cc)
target_compile_options(quadmr_python PRIVATE ${QUADMR_WARNINGS})
target_include_directories(quadmr_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The module sits above every layer, as the CLI does.
target_link_libraries(quadmr_python PRIVATE quadmr_studies)
set_target_properties(quadmr_python PROPERTIES
    OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY ${QUADMR_PYTHON_DIR}/quadmr)
# The pure-Python part, copied beside the extension at every build.
add_custom_command(TARGET quadmr_python POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different
            ${CMAKE_CURRENT_SOURCE_DIR}/quadmr/__init__.py ${QUADMR_PYTHON_DIR}/quadmr/__init__.py)

# Debian's python3 searches /usr/local/lib/python3.X/dist-packages (prefix /usr/local)
# and /usr/lib/python3/dist-packages (prefix /usr); any other prefix: PYTHONPATH.
set(QUADMR_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the quadmr package, relative to the prefix")
# OPTIONAL: installed only when built.  scripts/run-all.sh builds only quadmr and
# quadmr_bench, and `cmake --install` after it installs the libraries without the
# module (issue 36).  __init__.py is taken from the build tree, where the module's
# build puts it, so a half package (no _core) is never installed.
install(TARGETS quadmr_python LIBRARY DESTINATION ${QUADMR_PYTHON_INSTALL_DIR}/quadmr
        COMPONENT python OPTIONAL)
install(FILES ${QUADMR_PYTHON_DIR}/quadmr/__init__.py DESTINATION ${QUADMR_PYTHON_INSTALL_DIR}/quadmr
        COMPONENT python OPTIONAL)

if(QUADMR_BUILD_TESTS)
  # pytest, one ctest per test file (they run in parallel under ctest -j).
  file(GLOB QUADMR_PYTEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(file ${QUADMR_PYTEST_FILES})
    get_filename_component(name ${file} NAME_WE)
    string(REPLACE "test_" "" name ${name})
    add_test(NAME Python.${name}
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${file})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 300 LABELS python
        ENVIRONMENT "PYTHONPATH=${QUADMR_PYTHON_DIR};QUADMR_CLI=$<TARGET_FILE:quadmr>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  endforeach()
  # The example, headless, to its own folder.
  add_test(NAME Python.Notebook
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/notebook.py
                   ${PROJECT_BINARY_DIR}/notebook-out)
  set_tests_properties(Python.Notebook PROPERTIES TIMEOUT 300 LABELS python
      ENVIRONMENT "PYTHONPATH=${QUADMR_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  # cmake --install of the python component into a fresh prefix, then /usr/bin/python3
  # imports it from there and runs a model.
  add_test(NAME Python.InstalledModuleImports
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_check.sh ${PROJECT_BINARY_DIR}
                   ${QUADMR_PYTHON_INSTALL_DIR})
  set_tests_properties(Python.InstalledModuleImports PROPERTIES TIMEOUT 300 LABELS "python;install")
endif()
