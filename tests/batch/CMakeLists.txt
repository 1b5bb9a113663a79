# geomocap batch capture end to end, on small videos our renderer makes (three motions, 30
# frames at 160x120, and a longer one to interrupt): folder and manifest inputs, a corrupt
# video reported and the rest captured, resuming by content hash, shards that cover every clip
# once, Ctrl-C leaving no partial output, usage errors; and the Slurm example parses.
set(BATCH_VIDEOS_DIR ${CMAKE_CURRENT_BINARY_DIR}/videos)
foreach(motion walk wave jumping_jacks)
  add_test(NAME batch_video_${motion}_make
    COMMAND $<TARGET_FILE:geomocap> synth -q --motion ${motion} --view front --size 160x120 --frames 30 --rgb --video
      --out ${BATCH_VIDEOS_DIR}/${motion})
  set_tests_properties(batch_video_${motion}_make PROPERTIES FIXTURES_SETUP batch_videos TIMEOUT 120)
endforeach()
add_test(NAME batch_video_long_make
  COMMAND $<TARGET_FILE:geomocap> synth -q --motion walk --view front --size 160x120 --frames 240 --rgb --video
    --out ${BATCH_VIDEOS_DIR}/long)
set_tests_properties(batch_video_long_make PROPERTIES FIXTURES_SETUP batch_videos TIMEOUT 120)

add_executable(batch_capture_cli_test batch_capture_cli_test.cc)
target_link_libraries(batch_capture_cli_test PRIVATE nlohmann_json::nlohmann_json geomocap_test_support GTest::gtest_main
  geomocap_warnings geomocap_sanitize)
target_compile_definitions(batch_capture_cli_test PRIVATE
  GEOMOCAP_CLI="$<TARGET_FILE:geomocap>"
  BATCH_VIDEOS_DIR="${BATCH_VIDEOS_DIR}")
add_dependencies(batch_capture_cli_test geomocap)
gtest_discover_tests(batch_capture_cli_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED batch_videos)

find_program(BASH_EXECUTABLE bash)
if(BASH_EXECUTABLE)
  add_test(NAME batch_slurm_example_parses COMMAND ${BASH_EXECUTABLE} -n ${PROJECT_SOURCE_DIR}/scripts/slurm_batch_capture.sh)
else()
  message(STATUS "bash not found: the Slurm example's syntax check is off")
endif()
