# Models, registry and configuration; compiled into quadmr_core (methods/CMakeLists.txt).
set(QUADMR_MODEL_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/config.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/errors.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/partition.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/quadrotor.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/registry.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/verification.cc
    PARENT_SCOPE)
