# Exporters: BVH written and read back (our reader; assimp for the real-reader check), every
# rotation order, gimbal lock, presets, bad clips; glTF read back by tinygltf, our reader and
# assimp, key reduction, confidence. The real-clip tests read ../shared/data and
# skip with a message without it.
geomocap_test(exporters_test
  SOURCES bvh_writer_test.cc gltf_writer_test.cc gltf_load_test.cc assimp_writer_test.cc fbx_writer_test.cc
    export_skeleton_test.cc one_skeleton_test.cc test_clips.cc assimp_positions.cc fbx_records.cc
  LIBS geomocap::export_bvh geomocap::export_gltf geomocap::export_assimp geomocap::export_fbx geomocap::rig assimp::assimp
    TinyGLTF::TinyGLTF)
# gltf_load_test drives export_gltf's private loader (exporters/gltf/gltf_accessor.h) directly.
target_include_directories(exporters_test PRIVATE ${PROJECT_SOURCE_DIR}/exporters)

# The glTF files the outside readers check, with the clip's positions beside each.
add_executable(gltf_samples gltf_samples.cc test_clips.cc)
target_link_libraries(gltf_samples PRIVATE geomocap::export_gltf geomocap::rig geomocap_test_support GTest::gtest
  geomocap_warnings geomocap_sanitize)
target_compile_definitions(gltf_samples PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GEOMOCAP_SHARED_DIR="${GEOMOCAP_SHARED_DIR}")
set(GLTF_SAMPLES_DIR ${CMAKE_CURRENT_BINARY_DIR}/gltf_samples_out)
add_test(NAME gltf_samples COMMAND gltf_samples ${GLTF_SAMPLES_DIR})
set_tests_properties(gltf_samples PROPERTIES FIXTURES_SETUP gltf_samples)

# The FBX files three.js and Blender check, and one clip in every format (skeleton.bvh, .glb,
# .fbx, .dae), with the clip's positions beside each.
add_executable(scene_samples scene_samples.cc test_clips.cc)
target_link_libraries(scene_samples PRIVATE geomocap::export_fbx geomocap::export_bvh geomocap::export_gltf geomocap::export_assimp
  geomocap::rig geomocap_test_support GTest::gtest
  geomocap_warnings geomocap_sanitize)
set(SCENE_SAMPLES_DIR ${CMAKE_CURRENT_BINARY_DIR}/scene_samples_out)
add_test(NAME scene_samples COMMAND scene_samples ${SCENE_SAMPLES_DIR})
set_tests_properties(scene_samples PROPERTIES FIXTURES_SETUP scene_samples)

# A clip from the pipeline itself: track3d on the bundled masks, one camera, to BVH and GLB.
set(CAPTURE_CLIP_DIR ${CMAKE_CURRENT_BINARY_DIR}/capture_clip)
file(MAKE_DIRECTORY ${CAPTURE_CLIP_DIR})
add_test(NAME capture_clip_make
  COMMAND $<TARGET_FILE:geomocap> track3d -q --front ${PROJECT_SOURCE_DIR}/examples/sample_masks/masks
    --out ${CAPTURE_CLIP_DIR}/points.csv --bvh ${CAPTURE_CLIP_DIR}/clip.bvh --glb ${CAPTURE_CLIP_DIR}/clip.glb
    --fbx ${CAPTURE_CLIP_DIR}/clip.fbx --fps 8)
set_tests_properties(capture_clip_make PROPERTIES FIXTURES_SETUP capture_clip)

# The Khronos glTF Validator (0 errors and 0 warnings) and three.js (GLTFLoader and an
# AnimationMixer: every frame's joint positions within the manifest's tolerance), from the npm
# packages scripts/setup.sh installs in tests/js; they skip (exit 77) without them.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME gltf_khronos_validator
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/validate.mjs --manifest ${GLTF_SAMPLES_DIR})
  add_test(NAME gltf_three_playback
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/three_playback.mjs ${GLTF_SAMPLES_DIR})
  set_tests_properties(gltf_khronos_validator gltf_three_playback PROPERTIES
    FIXTURES_REQUIRED gltf_samples SKIP_RETURN_CODE 77 TIMEOUT 120)
  # three.js's FBXLoader on our binary FBX: every joint, every frame, in metres by the file's unit.
  add_test(NAME fbx_three_playback COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/three_playback.mjs ${SCENE_SAMPLES_DIR})
  set_tests_properties(fbx_three_playback PROPERTIES FIXTURES_REQUIRED scene_samples SKIP_RETURN_CODE 77 TIMEOUT 120)
  # One skeleton in three.js's BVH, glTF and FBX loaders: the same joint names and count, every
  # joint at the same place in every frame (1 mm).
  add_test(NAME same_skeleton_three COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/same_skeleton.mjs
    ${SCENE_SAMPLES_DIR}/skeleton_three.bvh ${SCENE_SAMPLES_DIR}/skeleton.glb ${SCENE_SAMPLES_DIR}/skeleton.fbx)
  set_tests_properties(same_skeleton_three PROPERTIES FIXTURES_REQUIRED scene_samples SKIP_RETURN_CODE 77 TIMEOUT 120)
  add_test(NAME gltf_khronos_validator_capture
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/validate.mjs ${CAPTURE_CLIP_DIR}/clip.glb)
  set_tests_properties(gltf_khronos_validator_capture PROPERTIES FIXTURES_REQUIRED capture_clip SKIP_RETURN_CODE 77 TIMEOUT 120)
else()
  message(STATUS "node not found: the glTF validator and three.js tests are not registered (scripts/setup.sh installs it)")
endif()

# Blender's own importers at their default settings (scripts/blender_check.py): our BVH (the
# blender preset) and GLBs stand upright at real height and
# face the front view, and the GLBs' joints are where the clip puts them. Blender is optional
# (scripts/setup.sh --full installs it): without it the tests say so and skip.
find_program(BLENDER_EXECUTABLE blender)
set(BLENDER_CHECK ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 2 --python ${PROJECT_SOURCE_DIR}/scripts/blender_check.py --)
if(BLENDER_EXECUTABLE)
  add_test(NAME blender_import_gltf_samples
    COMMAND ${BLENDER_CHECK} ${GLTF_SAMPLES_DIR}/vitruvian_motion.glb ${GLTF_SAMPLES_DIR}/vitruvian_motion.gltf
      ${GLTF_SAMPLES_DIR}/vitruvian_reduced.glb ${GLTF_SAMPLES_DIR}/vitruvian_bones_only.glb ${GLTF_SAMPLES_DIR}/cmu_131_01_first6.glb)
  # Every joint at every frame against the clip, nothing else: the test chain with per-joint
  # translations (a GLB), and real mocap with End Sites as our binary FBX (CMU 131_01, six
  # frames), in one Blender run.
  add_test(NAME blender_import_chain COMMAND ${BLENDER_CHECK} --positions-only ${GLTF_SAMPLES_DIR}/six_channels.glb
    ${SCENE_SAMPLES_DIR}/cmu_131_01_first6.fbx)
  set_tests_properties(blender_import_gltf_samples PROPERTIES FIXTURES_REQUIRED gltf_samples TIMEOUT 180)
  set_tests_properties(blender_import_chain PROPERTIES FIXTURES_REQUIRED "gltf_samples;scene_samples" TIMEOUT 180)
  # Our binary FBX through Blender's FBX importer: the scene at the clip's rate, every joint at
  # every frame within 1 mm (centimetre and metre files), upright and facing the front view.
  # (Not six_channels.fbx: the importer connects a bone that starts at its parent's tail, and a
  # connected bone cannot translate, so per-joint translations do not play there; docs/EXPORT.md.)
  add_test(NAME blender_import_fbx_samples
    COMMAND ${BLENDER_CHECK} --expect-fps 30 ${SCENE_SAMPLES_DIR}/vitruvian_motion.fbx ${SCENE_SAMPLES_DIR}/vitruvian_motion_m.fbx)
  # One skeleton in Blender's four importers, one import each: the same bones, heads, directions
  # and rolls at rest (--same-skeleton), and each file's every joint at every frame within 1 mm
  # of the clip.
  add_test(NAME blender_import_skeleton_formats COMMAND ${BLENDER_CHECK} --same-skeleton --positions-only
    ${SCENE_SAMPLES_DIR}/skeleton.bvh ${SCENE_SAMPLES_DIR}/skeleton.glb ${SCENE_SAMPLES_DIR}/skeleton.fbx ${SCENE_SAMPLES_DIR}/skeleton.dae)
  set_tests_properties(blender_import_fbx_samples blender_import_skeleton_formats
    PROPERTIES FIXTURES_REQUIRED scene_samples TIMEOUT 180)
  add_test(NAME blender_import_capture COMMAND ${BLENDER_CHECK} --expect-height 1.75 ${CAPTURE_CLIP_DIR}/clip.bvh ${CAPTURE_CLIP_DIR}/clip.glb
    ${CAPTURE_CLIP_DIR}/clip.fbx)
  set_tests_properties(blender_import_capture PROPERTIES FIXTURES_REQUIRED capture_clip TIMEOUT 180)
else()
  add_test(NAME blender_import COMMAND ${CMAKE_COMMAND} -E echo "SKIP: blender is not installed (scripts/setup.sh --full installs it)")
  set_tests_properties(blender_import PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
