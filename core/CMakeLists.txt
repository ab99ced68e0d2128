# Bottom layer: the system interface (OdeSystem), partitions, errors.
quadmr_layer(quadmr_core FOLDER core
  SOURCES errors.cc ode_system.cc partition.cc
  EXTERNAL Eigen3::Eigen fmt::fmt)
