# Inverse kinematics (thesis 4.2): the planar two-link solver of eq. 4.2-4.6 with joint ranges,
# and the 2D animation model of 4.2.2 on a rig's proportions. The 3D solver (Ceres, private)
# joins it here.
geomocap_module(ik
  SOURCES two_link.cc planar_body.cc
  PUBLIC_DEPS geomocap::core geomocap::rig
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
