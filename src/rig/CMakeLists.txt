# Skeletons, poses, clips, forward kinematics, sampling and the BVH reader. Eigen only (public
# through core): no OpenCV, so IK, animation and the exporters build on this without images.
geomocap_module(rig
  SOURCES skeleton.cc pose.cc kinematics.cc bvh_reader.cc rig_json.cc smoothing.cc
  PUBLIC_DEPS geomocap::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
