# The models: the quadrotor of eq. (1) with its controller (and with rotor dynamics,
# SPEC 1.6), the verification problems.
# They know the system interface only, not the integrators.
quadmr_layer(quadmr_models FOLDER models
  SOURCES quadrotor.cc quadrotor_rotors.cc swarm.cc swarm_batched.cc verification.cc
  DEPENDS quadmr_core
  EXTERNAL hwy::hwy)
# The library is position-independent (the Python module links it); without this GCC
# assumes any exported function may be interposed at load time and inlines none of them
# into its callers in the same file, so the RHS's pieces stayed calls (issue 27's
# profile).  Nothing interposes them.  Inlining leaves every result bit for bit (no FMA
# contraction on the x86-64 baseline).
target_compile_options(quadmr_models PRIVATE -fno-semantic-interposition)
