# geomocap live: the live module (paced source, messages), the WebSocket server with real
# sockets, the VMC sender against an OSC listener, and the command end to end on the capture
# sequence (tests/capture) played at its rate: the stream, VMC, the recording, Ctrl-C, bad inputs.
geomocap_test(live_library_test SOURCES live_library_test.cc LIBS geomocap::live geomocap::rig nlohmann_json::nlohmann_json opencv_imgproc)
geomocap_test(live_server_test SOURCES ws_server_test.cc LIBS geomocap_live_net Boost::headers nlohmann_json::nlohmann_json)

# End to end, on tests/capture's sequence (its fixture makes it).
add_executable(live_cli_test live_cli_test.cc)
target_link_libraries(live_cli_test PRIVATE geomocap::rig Boost::headers PkgConfig::liblo nlohmann_json::nlohmann_json
  geomocap_test_support GTest::gtest_main geomocap_warnings geomocap_sanitize)
target_compile_definitions(live_cli_test PRIVATE
  GEOMOCAP_CLI="$<TARGET_FILE:geomocap>"
  CAPTURE_SEQUENCE_DIR="${PROJECT_BINARY_DIR}/tests/capture/sequence")
add_dependencies(live_cli_test geomocap)
gtest_discover_tests(live_cli_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED capture_sequence)

# The live page in headless Chromium (playwright-core, as tests/viewer): it connects, drives our
# avatar with every bone within 1e-4 m of the stream, upright; and, retargeted through the bone
# maps, another GLB (tests/viewer's track3d clip, Blender bone frames). Skips (77) without
# chromium or the npm packages; not registered without node, nor in the sanitizer suite (the
# page's JavaScript is what it tests; live_cli_test and live_server_test run the C++ under the
# sanitizers: tests/viewer says the same of viewer_chromium).
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE AND NOT GEOMOCAP_SANITIZE)
  add_test(NAME live_chromium
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/live/live_chromium_test.mjs --geomocap $<TARGET_FILE:geomocap>
      --video ${PROJECT_BINARY_DIR}/tests/capture/sequence/front/video.avi
      --background ${PROJECT_BINARY_DIR}/tests/capture/sequence/front/background.png
      --avatar ${PROJECT_BINARY_DIR}/tests/viewer/clip/clip.glb)
  set_tests_properties(live_chromium PROPERTIES FIXTURES_REQUIRED "capture_sequence;viewer_clip" SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
