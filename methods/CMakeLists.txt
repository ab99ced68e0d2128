# The integrators (hand-written, and the SUNDIALS wrappers in sundials/) and their
# registry.  They know the system interface only, not the models.
quadmr_layer(quadmr_methods FOLDER methods
  SOURCES batched_integrators.cc integrate.cc esdirk.cc integrator_registry.cc mr_fleet.cc mri_adaptive.cc mri_adaptive_tables.cc
          run_record.cc
          sundials/arkode_erk.cc sundials/arkode_imex.cc sundials/arkode_mri.cc sundials/arkode_mri_implicit.cc
          sundials/cvode.cc sundials/flags.cc sundials/holders.cc sundials/integrator_base.cc
          sundials/linear_solver.cc sundials/tables.cc
  DEPENDS quadmr_core
  EXTERNAL SUNDIALS::arkode_shared SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
           SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
           SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunlinsolklu_shared
           SUNDIALS::sunlinsolspgmr_shared)
