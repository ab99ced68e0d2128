# The core library: models (models/), integrators and the problem glue (methods/).
# SUNDIALS wrappers are listed in QUADMR_SUNDIALS_SOURCES.
set(QUADMR_METHOD_SOURCES
    integrate.cc
    integrator_registry.cc
    problem.cc
    run_record.cc)
set(QUADMR_SUNDIALS_SOURCES
    sundials_arkode_erk.cc
    sundials_arkode_mri.cc
    sundials_cvode.cc
    sundials_support.cc)

add_library(quadmr_core ${QUADMR_MODEL_SOURCES} ${QUADMR_METHOD_SOURCES} ${QUADMR_SUNDIALS_SOURCES})
add_library(quadmr::core ALIAS quadmr_core)
target_compile_options(quadmr_core PRIVATE ${QUADMR_WARNINGS})
target_include_directories(quadmr_core PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/quadmr>)
target_link_libraries(quadmr_core PUBLIC
    Eigen3::Eigen fmt::fmt tomlplusplus::tomlplusplus
    SUNDIALS::arkode_shared SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
    SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
    SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunlinsolklu_shared)
set_target_properties(quadmr_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
