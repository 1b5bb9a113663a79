geomocap_test(pipeline_test SOURCES parallel_test.cc batch_tables_test.cc sequence_spec_test.cc segmentation_eval_test.cc extraction_accuracy_test.cc label_accuracy_test.cc track_accuracy_test.cc pose2d_accuracy_test.cc track3d_accuracy_test.cc pose3d_accuracy_test.cc
  LIBS geomocap::pipeline geomocap::evaluation geomocap::synth opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)

# The capture's long-input path (streamed writers, the clip grown pose by pose): the same bytes
# and clips as the whole-in-memory one.
geomocap_test(capture_stream_test SOURCES capture_stream_test.cc ../exporters/test_clips.cc
  LIBS geomocap::pipeline geomocap::export_bvh geomocap::export_gltf geomocap::rig)

# An hour of video through `geomocap capture` (scripts/long_input.sh: peak RSS within 10 % of a
# minute's, frame rate by tenth of the run). Ten minutes or more, so only with
# -DGEOMOCAP_LONG_TESTS=ON, and labelled "long" (ctest -L long).
if(GEOMOCAP_LONG_TESTS)
  add_test(NAME capture_long_input COMMAND ${PROJECT_SOURCE_DIR}/scripts/long_input.sh --build ${PROJECT_BINARY_DIR})
  set_tests_properties(capture_long_input PROPERTIES LABELS long TIMEOUT 7200)
endif()
