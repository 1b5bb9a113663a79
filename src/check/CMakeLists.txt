# `geomocap check`: is a BVH or glTF clip, anyone's, sound enough to import? Reads the files
# through the strict BVH reader and export_gltf's plain-struct keys (no tinygltf here); links
# pipeline privately for one thing, a VRM's own humanoid bone map (LoadCharacterFile).
geomocap_module(check
  SOURCES clip_check.cc khronos_validator.cc clip_check_report.cc
  PUBLIC_DEPS geomocap::core
  PRIVATE_DEPS geomocap::rig geomocap::retarget geomocap::export_gltf geomocap::pipeline nlohmann_json::nlohmann_json)
