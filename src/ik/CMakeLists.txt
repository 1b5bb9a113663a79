# Inverse kinematics (thesis 4.2): the planar two-link solver of eq. 4.2-4.6 with joint ranges.
# Eigen only, through core; the 3D solver (Ceres, private) joins it here.
geomocap_module(ik
  SOURCES two_link.cc
  PUBLIC_DEPS geomocap::core)
