# Retargeting: self-retarget, T/A-pose, root scaling, automatic bone maps, files (avatars from
# ../shared when present; skipped with a message without it).
geomocap_test(retarget_test
  SOURCES retarget_test.cc ../exporters/test_clips.cc
  LIBS geomocap::retarget geomocap::pipeline geomocap::evaluation geomocap::export_gltf geomocap::rig TinyGLTF::TinyGLTF)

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
# Blender's glTF importer plays the retargeted clip: the first animation, the armature's active
# action (scripts/blender_check.py --expect-action); skipped with a message without Blender.
find_program(BLENDER_EXECUTABLE blender)
if(BLENDER_EXECUTABLE)
  set(BLENDER_CHECK ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 2 --python ${PROJECT_SOURCE_DIR}/scripts/blender_check.py --)
  add_test(NAME blender_retarget_plays_the_new_clip
    COMMAND ${BLENDER_CHECK} --expect-action cmu_131_01_first6 ${RETARGET_SAMPLES_DIR}/cmu_on_vitruvian.glb)
  set_tests_properties(blender_retarget_plays_the_new_clip PROPERTIES FIXTURES_REQUIRED retarget_samples TIMEOUT 180)
  if(EXISTS "${GEOMOCAP_SHARED_DIR}/data/avatars/robot-expressive/RobotExpressive.glb")
    # RobotExpressive has 14 clips of its own: ours must still be the one that plays.
    add_test(NAME blender_retarget_plays_the_new_clip_robot
      COMMAND ${BLENDER_CHECK} --expect-action cmu_02_01 ${RETARGET_SAMPLES_DIR}/cmu_walk_on_robot.glb)
    set_tests_properties(blender_retarget_plays_the_new_clip_robot PROPERTIES FIXTURES_REQUIRED retarget_samples TIMEOUT 180)
  endif()
else()
  add_test(NAME blender_retarget COMMAND ${CMAKE_COMMAND} -E echo "SKIP: blender is not installed (scripts/setup.sh --full installs it)")
  set_tests_properties(blender_retarget PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
