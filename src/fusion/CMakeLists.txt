# Two orthogonal views fused into 3D crucial points and tracked in 3D (thesis 4.1). Plain data:
# Eigen only, through core.
geomocap_module(fusion
  SOURCES two_view.cc
  PUBLIC_DEPS geomocap::core)
