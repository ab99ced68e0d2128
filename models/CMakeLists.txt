# The models: the quadrotor of eq. (1) with its controller (and with rotor dynamics,
# SPEC 1.6), the verification problems.
# They know the system interface only, not the integrators.
quadmr_layer(quadmr_models FOLDER models
  SOURCES quadrotor.cc quadrotor_rotors.cc swarm.cc swarm_batched.cc verification.cc
  DEPENDS quadmr_core
  EXTERNAL hwy::hwy)
