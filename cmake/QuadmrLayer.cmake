# quadmr_layer(<target> FOLDER <dir> SOURCES <files...> DEPENDS <layer targets...>
#              [EXTERNAL <imported targets...>])
#
# One layer = one folder = one library.  A layer sees the headers of the layers it
# DEPENDS on (transitively) and its own, nothing else: its include directory is a
# folder of the build tree holding one symbolic link, <dir> -> the source folder, so
# `#include "<dir>/x.h"` resolves there and an include of a layer it does not depend
# on ("No such file or directory") fails the build.  That is the layering check;
# tests/layering/ shows it failing on a deliberately wrong include.

# The include directory that exposes <folder> alone (a link to the source folder).
function(quadmr_layer_include_dir folder out_var)
  set(inc ${PROJECT_BINARY_DIR}/layers/${folder})
  file(MAKE_DIRECTORY ${inc})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${inc}/${folder} SYMBOLIC)
  set(${out_var} ${inc} PARENT_SCOPE)
endfunction()

function(quadmr_layer target)
  cmake_parse_arguments(L "" "FOLDER" "SOURCES;DEPENDS;EXTERNAL" ${ARGN})
  quadmr_layer_include_dir(${L_FOLDER} inc)
  add_library(${target} ${L_SOURCES})
  target_compile_options(${target} PRIVATE ${QUADMR_WARNINGS})
  target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${inc}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/quadmr>)
  target_link_libraries(${target} PUBLIC ${L_DEPENDS} ${L_EXTERNAL})
  string(REPLACE "quadmr_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name}
                                             POSITION_INDEPENDENT_CODE ON)
  add_library(quadmr::${export_name} ALIAS ${target})
endfunction()
