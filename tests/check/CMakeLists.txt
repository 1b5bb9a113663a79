# geomocap check: clips from our exporters pass; corrupted copies (NaN in a BVH, a truncated GLB,
# a non-unit quaternion, a flip, a sliding foot, no clip at all) fail or warn with the figures
# and names that say why; the command's exit codes; real CMU and Khronos files from ../shared
# (skipped with a message without it).
geomocap_test(check_test
  SOURCES clip_check_test.cc ../exporters/test_clips.cc
  LIBS geomocap::check geomocap::export_gltf geomocap::export_bvh geomocap::retarget geomocap::rig nlohmann_json::nlohmann_json)
add_dependencies(check_test geomocap)
