# The layer that joins models and methods: a problem (a model instance that runs any
# integrator), the model catalog (registry) and the TOML configuration.
quadmr_layer(quadmr_simulation FOLDER simulation
  SOURCES additive_splits.cc config.cc limits.cc problem.cc registry.cc
  DEPENDS quadmr_models quadmr_methods
  EXTERNAL tomlplusplus::tomlplusplus)
