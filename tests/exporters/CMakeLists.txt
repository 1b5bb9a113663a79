# Exporters: BVH written and read back (our reader; assimp for the real-reader check), every
# rotation order, gimbal lock, presets, bad clips; glTF read back by tinygltf, our reader and
# assimp, key reduction, confidence. The real-clip tests read ../shared/data and
# skip with a message without it.
geomocap_test(exporters_test
  SOURCES bvh_writer_test.cc gltf_writer_test.cc test_clips.cc
  LIBS geomocap::export_bvh geomocap::export_gltf geomocap::rig assimp::assimp TinyGLTF::TinyGLTF)

# The glTF files the outside readers check, with the clip's positions beside each.
add_executable(gltf_samples gltf_samples.cc test_clips.cc)
target_link_libraries(gltf_samples PRIVATE geomocap::export_gltf geomocap::rig geomocap_test_support GTest::gtest
  geomocap_warnings geomocap_sanitize)
target_compile_definitions(gltf_samples PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GEOMOCAP_SHARED_DIR="${GEOMOCAP_SHARED_DIR}")
set(GLTF_SAMPLES_DIR ${CMAKE_CURRENT_BINARY_DIR}/gltf_samples_out)
add_test(NAME gltf_samples COMMAND gltf_samples ${GLTF_SAMPLES_DIR})
set_tests_properties(gltf_samples PROPERTIES FIXTURES_SETUP gltf_samples)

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
else()
  message(STATUS "node not found: the glTF validator and three.js tests are not registered (scripts/setup.sh installs it)")
endif()
