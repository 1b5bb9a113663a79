# Google Benchmark programs. Each prints its own baseline (measured in the same run) and the
# ratio of every measured stage to it.
add_executable(features_bench features_bench.cc bench_report.cc)
target_link_libraries(features_bench PRIVATE geomocap::features geomocap::synth geomocap::media
  opencv_imgproc opencv_imgcodecs benchmark::benchmark geomocap_warnings)
target_compile_definitions(features_bench PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The benchmark must keep working: a smoke run of a few iterations in the test suite (it
# asserts nothing about speed; the targets are read from a full run).
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.features_smoke
           COMMAND features_bench --benchmark_filter=320x240 --benchmark_min_time=0.001
                   --benchmark_repetitions=1)
endif()

# Synthetic mask rendering against PNG-encoding the same mask (bench/synth_bench.cc).
add_executable(synth_bench synth_bench.cc bench_report.cc)
target_link_libraries(synth_bench PRIVATE geomocap::synth geomocap::rig opencv_imgcodecs benchmark::benchmark
  geomocap_warnings)
target_compile_definitions(synth_bench PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.synth_smoke
           COMMAND synth_bench --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()

# Intra-image labelling (skeleton, pruning, maps, torso, classification) against extraction.
add_executable(label_bench label_bench.cc bench_report.cc)
target_link_libraries(label_bench PRIVATE geomocap::features geomocap::label geomocap::synth benchmark::benchmark
  geomocap_warnings)
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.label_smoke COMMAND label_bench --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()
