# tests/bad_inputs: the bad-input catalogue (docs/ROBUSTNESS.md). Every row runs the geomocap
# binary on a broken input that the test makes (from a small walk it renders once into this
# build folder) and checks the exit code, the message, and that the output folder holds no new
# file afterwards. `ctest -R bad_inputs` runs it.
geomocap_test(bad_inputs_test SOURCES bad_inputs_test.cc
  LIBS opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
target_compile_definitions(bad_inputs_test PRIVATE BAD_INPUTS_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(bad_inputs_test geomocap)
