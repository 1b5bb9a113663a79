# Retargeting: self-retarget, T/A-pose, root scaling, automatic bone maps, files (avatars from
# ../shared when present; skipped with a message without it).
geomocap_test(retarget_test
  SOURCES retarget_test.cc ../exporters/test_clips.cc
  LIBS geomocap::retarget geomocap::pipeline geomocap::export_gltf geomocap::rig TinyGLTF::TinyGLTF)

# Retargeted avatars for the outside readers, with the clip's positions beside each.
add_executable(retarget_samples retarget_samples.cc)
target_link_libraries(retarget_samples PRIVATE geomocap::pipeline geomocap::export_gltf geomocap::rig geomocap_test_support
  geomocap_warnings geomocap_sanitize)
set(RETARGET_SAMPLES_DIR ${CMAKE_CURRENT_BINARY_DIR}/retarget_samples_out)
add_test(NAME retarget_samples COMMAND retarget_samples ${RETARGET_SAMPLES_DIR})
set_tests_properties(retarget_samples PROPERTIES FIXTURES_SETUP retarget_samples)
# The Khronos validator (no issue the avatar did not have) and three.js (every frame's joints).
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME retarget_khronos_validator
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/validate.mjs --manifest ${RETARGET_SAMPLES_DIR})
  add_test(NAME retarget_three_playback
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/three_playback.mjs ${RETARGET_SAMPLES_DIR})
  set_tests_properties(retarget_khronos_validator retarget_three_playback PROPERTIES
    FIXTURES_REQUIRED retarget_samples SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
