# geomocap capture end to end, on a sequence our renderer makes (a textured person walking in
# a textured room, two views, as colour video): the clip's files read back by our readers,
# assimp, the Khronos validator and three.js; every target preset upright at the subject's
# height; a corrupt video, a video with no one in it, a person who leaves midway, bad paths;
# roundtrip's clip byte for byte the capture's of the same video.
set(CAPTURE_SEQUENCE_DIR ${CMAKE_CURRENT_BINARY_DIR}/sequence)
add_test(NAME capture_sequence_make
  COMMAND $<TARGET_FILE:geomocap> synth -q --motion walk --view both --size 320x240 --frames 90 --rgb --video
    --out ${CAPTURE_SEQUENCE_DIR})
set_tests_properties(capture_sequence_make PROPERTIES FIXTURES_SETUP capture_sequence TIMEOUT 300)

add_executable(capture_test capture_test.cc)
target_link_libraries(capture_test PRIVATE geomocap::pipeline geomocap::rig geomocap::export_gltf geomocap::eval assimp::assimp
  opencv_videoio opencv_imgcodecs nlohmann_json::nlohmann_json geomocap_test_support GTest::gtest_main geomocap_warnings geomocap_sanitize)
target_compile_definitions(capture_test PRIVATE
  GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GEOMOCAP_CLI="$<TARGET_FILE:geomocap>"
  CAPTURE_SEQUENCE_DIR="${CAPTURE_SEQUENCE_DIR}")
add_dependencies(capture_test geomocap)
gtest_discover_tests(capture_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED capture_sequence)

# pipeline::Capture as a library call on the same sequence: the sink, cancellation, a side video
# that ends early, a person entering late, the background policies.
add_executable(capture_session_test capture_session_test.cc)
target_link_libraries(capture_session_test PRIVATE geomocap::pipeline geomocap::media geomocap::rig opencv_imgcodecs
  geomocap_test_support GTest::gtest_main geomocap_warnings geomocap_sanitize)
target_compile_definitions(capture_session_test PRIVATE CAPTURE_SEQUENCE_DIR="${CAPTURE_SEQUENCE_DIR}")
gtest_discover_tests(capture_session_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED capture_sequence)

# The files the outside readers check: one capture of the sequence, two views.
set(CAPTURE_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/out)
file(MAKE_DIRECTORY ${CAPTURE_OUT_DIR})
add_test(NAME capture_outputs_make
  COMMAND $<TARGET_FILE:geomocap> capture -q ${CAPTURE_SEQUENCE_DIR}/front/video.avi --side ${CAPTURE_SEQUENCE_DIR}/side/video.avi
    --background ${CAPTURE_SEQUENCE_DIR}/front/background.png --side-background ${CAPTURE_SEQUENCE_DIR}/side/background.png
    -o ${CAPTURE_OUT_DIR}/clip.bvh --glb ${CAPTURE_OUT_DIR}/clip.glb --fbx ${CAPTURE_OUT_DIR}/clip.fbx --target three)
set_tests_properties(capture_outputs_make PROPERTIES FIXTURES_SETUP capture_outputs FIXTURES_REQUIRED capture_sequence TIMEOUT 300)
# Every joint at every frame of the capture's BVH as our reader places it: the positions every
# outside reader of every format is held to (clip_positions.cc), beside the files.
add_executable(clip_positions clip_positions.cc)
target_link_libraries(clip_positions PRIVATE geomocap::rig geomocap_warnings geomocap_sanitize)
add_test(NAME capture_outputs_positions COMMAND clip_positions ${CAPTURE_OUT_DIR}/clip.bvh ${CAPTURE_OUT_DIR}/clip.positions.csv)
set_tests_properties(capture_outputs_positions PROPERTIES FIXTURES_SETUP capture_outputs DEPENDS capture_outputs_make)
file(WRITE ${CAPTURE_OUT_DIR}/manifest.tsv "clip.glb\tclip.positions.csv\t0.001\nclip.fbx\tclip.positions.csv\t0.001\n")
find_program(BLENDER_EXECUTABLE blender)
if(BLENDER_EXECUTABLE)
  # The same capture as the demo writes it (the default blender preset): BVH, GLB, FBX and
  # Collada, for Blender's importers.
  set(CAPTURE_BLENDER_DIR ${CMAKE_CURRENT_BINARY_DIR}/out_blender)
  file(MAKE_DIRECTORY ${CAPTURE_BLENDER_DIR})
  add_test(NAME capture_outputs_make_blender
    COMMAND $<TARGET_FILE:geomocap> capture -q ${CAPTURE_SEQUENCE_DIR}/front/video.avi --side ${CAPTURE_SEQUENCE_DIR}/side/video.avi
      --background ${CAPTURE_SEQUENCE_DIR}/front/background.png --side-background ${CAPTURE_SEQUENCE_DIR}/side/background.png
      -o ${CAPTURE_BLENDER_DIR}/clip.bvh --glb ${CAPTURE_BLENDER_DIR}/clip.glb --fbx ${CAPTURE_BLENDER_DIR}/clip.fbx
      --dae ${CAPTURE_BLENDER_DIR}/clip.dae)
  set_tests_properties(capture_outputs_make_blender PROPERTIES FIXTURES_SETUP capture_outputs_blender
    FIXTURES_REQUIRED capture_sequence TIMEOUT 300)
  add_test(NAME capture_outputs_positions_blender
    COMMAND clip_positions ${CAPTURE_BLENDER_DIR}/clip.bvh ${CAPTURE_BLENDER_DIR}/clip.positions.csv)
  set_tests_properties(capture_outputs_positions_blender PROPERTIES FIXTURES_SETUP capture_outputs_blender
    DEPENDS capture_outputs_make_blender)
  set(BLENDER_CHECK ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 2 --python ${PROJECT_SOURCE_DIR}/scripts/blender_check.py --)
  # Blender's four importers at their defaults, one import each: one skeleton (the same 22
  # bones, heads, axes and rolls at rest); each file's every joint at every keyed frame within
  # 1 mm of the BVH as our reader places it (clip.positions.csv), upright at 1.75 m, its action
  # 89 / 30 s long, with its lowest foot joint within 7 cm of the floor where it is still (this
  # walk crosses the view: the facing is printed, not held); the FBX sets the scene to 30 fps.
  add_test(NAME capture_blender_import COMMAND ${BLENDER_CHECK} --same-skeleton --expect-height 1.75 --floor 0.07 --any-facing
    --expect-fps 30 --expect-length 2.96667 ${CAPTURE_BLENDER_DIR}/clip.bvh ${CAPTURE_BLENDER_DIR}/clip.glb
    ${CAPTURE_BLENDER_DIR}/clip.fbx ${CAPTURE_BLENDER_DIR}/clip.dae)
  set_tests_properties(capture_blender_import PROPERTIES FIXTURES_REQUIRED capture_outputs_blender TIMEOUT 180)
else()
  add_test(NAME capture_blender COMMAND ${CMAKE_COMMAND} -E echo "SKIP: blender is not installed (scripts/setup.sh --full installs it)")
  set_tests_properties(capture_blender PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME capture_khronos_validator COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/validate.mjs ${CAPTURE_OUT_DIR}/clip.glb)
  # three.js's BVHLoader stands the three preset's figure on the floor: the lowest foot point
  # within 7 cm (the contact height foot locking uses, 4 % of 1.75 m) in every frame where it is
  # still; the tracked feet of this small noisy sequence sit 2.9 cm up in the median. Before the
  # preset zeroed the root's OFFSET, BVHLoader added it to the positions: 0.93 m up.
  add_test(NAME capture_three_bvh_loader
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/bvh_load.mjs --expect-height 1.75 --expect-frames 90 --floor 0.07
      ${CAPTURE_OUT_DIR}/clip.bvh)
  # three.js's three loaders on the capture: the same 22 joints, every one within 1 mm of the
  # others at every frame; GLTFLoader's and FBXLoader's within 1 mm of the BVH as our reader
  # places it (clip.positions.csv, manifest.tsv), the clip's length.
  add_test(NAME capture_three_same_skeleton COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/same_skeleton.mjs
    ${CAPTURE_OUT_DIR}/clip.bvh ${CAPTURE_OUT_DIR}/clip.glb ${CAPTURE_OUT_DIR}/clip.fbx)
  add_test(NAME capture_three_playback COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/js/three_playback.mjs ${CAPTURE_OUT_DIR})
  set_tests_properties(capture_khronos_validator capture_three_bvh_loader capture_three_same_skeleton capture_three_playback PROPERTIES
    FIXTURES_REQUIRED capture_outputs SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# The whole command, every output on, under a leak checker: LeakSanitizer in the sanitizer
# build (with ASan: also no invalid access), Valgrind's memcheck in the plain build (also no use
# of uninitialised memory). Through decoding, segmentation, tracking, IK, clean-up and every
# writer: BVH, GLB, report, confidence CSV, overlay video and contact sheet.
set(CAPTURE_LEAK_DIR ${CMAKE_CURRENT_BINARY_DIR}/leak_check)
file(MAKE_DIRECTORY ${CAPTURE_LEAK_DIR})
set(CAPTURE_ALL_OUTPUTS capture -q ${CAPTURE_SEQUENCE_DIR}/front/video.avi --side ${CAPTURE_SEQUENCE_DIR}/side/video.avi
  --background ${CAPTURE_SEQUENCE_DIR}/front/background.png --side-background ${CAPTURE_SEQUENCE_DIR}/side/background.png
  -o ${CAPTURE_LEAK_DIR}/clip.bvh --glb ${CAPTURE_LEAK_DIR}/clip.glb --report ${CAPTURE_LEAK_DIR}/report.json
  --overlay ${CAPTURE_LEAK_DIR}/overlay.avi --contact-sheet ${CAPTURE_LEAK_DIR}/sheet.png --confidence ${CAPTURE_LEAK_DIR}/clip.csv)
find_program(VALGRIND_EXECUTABLE valgrind)
if(GEOMOCAP_SANITIZE)
  add_test(NAME capture_leak_check COMMAND $<TARGET_FILE:geomocap> ${CAPTURE_ALL_OUTPUTS})
  set_tests_properties(capture_leak_check PROPERTIES FIXTURES_REQUIRED capture_sequence TIMEOUT 600 LABELS memcheck
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;LSAN_OPTIONS=report_objects=1")
elseif(VALGRIND_EXECUTABLE)
  add_test(NAME capture_leak_check
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_valgrind.sh ${CMAKE_CURRENT_SOURCE_DIR}/valgrind.supp
      $<TARGET_FILE:geomocap> ${CAPTURE_ALL_OUTPUTS})
  set_tests_properties(capture_leak_check PROPERTIES FIXTURES_REQUIRED capture_sequence TIMEOUT 900 LABELS memcheck
    SKIP_RETURN_CODE 77)
endif()
