# Shared evaluation for studies and bench: SPEC 3's error metrics, references, timing.
quadmr_layer(quadmr_evaluation FOLDER evaluation
  SOURCES check_model.cc metrics.cc references.cc timing.cc
  DEPENDS quadmr_simulation)
