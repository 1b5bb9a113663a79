# Google Benchmark programs. Each prints its own baseline (measured in the same run) and the
# ratio of every measured stage to it.

# What the programs share: the median-collecting runner and the benchmark masks.
add_library(geomocap_bench_common STATIC bench_report.cc bench_frames.cc)
target_link_libraries(geomocap_bench_common
  PUBLIC benchmark::benchmark opencv_core geomocap::media
  PRIVATE geomocap::synth opencv_imgproc opencv_imgcodecs geomocap_warnings)
target_compile_definitions(geomocap_bench_common PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(features_bench features_bench.cc)
target_link_libraries(features_bench PRIVATE geomocap_bench_common geomocap::features geomocap::synth
  opencv_imgproc geomocap_warnings)

# The benchmark must keep working: a smoke run of a few iterations in the test suite (it
# asserts nothing about speed; the targets are read from a full run).
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.features_smoke
           COMMAND features_bench --benchmark_filter=320x240 --benchmark_min_time=0.001
                   --benchmark_repetitions=1)
endif()

# Synthetic mask rendering against PNG-encoding the same mask (bench/synth_bench.cc).
add_executable(synth_bench synth_bench.cc)
target_link_libraries(synth_bench PRIVATE geomocap_bench_common geomocap::synth geomocap::rig opencv_imgcodecs
  geomocap_warnings)
target_compile_definitions(synth_bench PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.synth_smoke
           COMMAND synth_bench --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()

# Intra-image labelling (skeleton, pruning, maps, torso, classification) against extraction.
add_executable(label_bench label_bench.cc)
target_link_libraries(label_bench PRIVATE geomocap_bench_common geomocap::features geomocap::label geomocap::synth
  geomocap_warnings)
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.label_smoke COMMAND label_bench --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()

# The Bayesian tracker, its silhouette measures and the whole masks -> track pipeline against
# extraction.
add_executable(track_bench track_bench.cc)
target_link_libraries(track_bench PRIVATE geomocap_bench_common geomocap::pipeline geomocap::features geomocap::label
  geomocap_warnings)
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.track_smoke COMMAND track_bench --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()

# Segmentation (WHT, naive, MOG2, KNN) and the whole video -> masks path against MJPG and H.264 decoding.
add_executable(segment_bench segment_bench.cc)
target_link_libraries(segment_bench PRIVATE geomocap_bench_common geomocap::segment geomocap::media geomocap::synth opencv_videoio
  geomocap_warnings)
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.segment_smoke COMMAND segment_bench --benchmark_filter=320x240 --benchmark_min_time=0.001
                   --benchmark_repetitions=1)
endif()

# Inverse kinematics: the planar two-link solver and the 2D body model against forward kinematics.
add_executable(ik_bench ik_bench.cc)
target_link_libraries(ik_bench PRIVATE geomocap_bench_common geomocap::ik geomocap_warnings)
target_compile_definitions(ik_bench PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.ik_smoke COMMAND ik_bench --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()

# Export: a 10,000-frame clip to BVH and GLB against its forward kinematics (bench/export_bench.cc).
add_executable(export_bench export_bench.cc)
target_link_libraries(export_bench PRIVATE geomocap_bench_common geomocap::export_bvh geomocap::export_gltf geomocap::rig geomocap_warnings)
target_compile_definitions(export_bench PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.export_smoke COMMAND export_bench --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()

# Retargeting: a 10,000-frame clip onto another rig, with and without foot locking (bench/retarget_bench.cc).
add_executable(retarget_bench retarget_bench.cc)
target_link_libraries(retarget_bench PRIVATE geomocap_bench_common geomocap::retarget geomocap::rig geomocap_warnings)
target_compile_definitions(retarget_bench PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.retarget_smoke COMMAND retarget_bench --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()

# The whole capture per frame against decoding the same video (bench/capture_bench.cc).
add_executable(capture_bench capture_bench.cc)
target_link_libraries(capture_bench PRIVATE geomocap_bench_common geomocap::pipeline geomocap::media geomocap::synth geomocap::rig
  opencv_videoio opencv_imgcodecs geomocap_warnings)
target_compile_definitions(capture_bench PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(GEOMOCAP_BUILD_TESTS)
  add_test(NAME bench.capture_smoke COMMAND capture_bench --benchmark_filter=320x240 --benchmark_min_time=0.001
                   --benchmark_repetitions=1)
endif()

# `geomocap live`'s chain played at the video's rate (bench/live_bench.cc): the latency from a
# frame's arrival to its pose message and the frames dropped, against decoding.
add_executable(live_bench live_bench.cc)
target_link_libraries(live_bench PRIVATE geomocap_bench_common geomocap::pipeline geomocap::live geomocap_live_net geomocap::media
  geomocap::synth geomocap::rig geomocap::export_bvh Boost::headers opencv_videoio opencv_imgcodecs geomocap_warnings)
target_compile_definitions(live_bench PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
