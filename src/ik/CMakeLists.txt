# Inverse kinematics (thesis 4.2): the planar two-link solver of eq. 4.2-4.6 with joint ranges,
# the 2D animation model of 4.2.2 on a rig's proportions, and the 3D solver on a rig with Ceres
# (private: nothing of Ceres in the headers).
geomocap_module(ik
  SOURCES two_link.cc planar_body.cc solver.cc body_model.cc body_fit.cc body_fit_cost.cc foot_contact.cc travel_heading.cc
  PUBLIC_DEPS geomocap::core geomocap::rig
  PRIVATE_DEPS nlohmann_json::nlohmann_json Ceres::ceres)
