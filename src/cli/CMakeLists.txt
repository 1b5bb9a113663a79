# What the subcommands share (one error path, the outputs checked and committed all or none,
# the resume stamps' hashing, batch capture's manifest and summary table, the interrupt flag): a
# library of its own so that tests/cli tests it without the binary. Not installed: the public API is the modules', this is the command line's.
add_library(geomocap_cli_common STATIC common.cc output_set.cc file_hash.cc capture_manifest.cc capture_table.cc batch_job.cc interrupt.cc)
target_include_directories(geomocap_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(geomocap_cli_common
  PUBLIC geomocap::core geomocap::media CLI11::CLI11 opencv_core
  PRIVATE PkgConfig::xxhash nlohmann_json::nlohmann_json geomocap_warnings geomocap_sanitize)

add_executable(geomocap main.cc cmd_features.cc cmd_eval.cc cmd_synth.cc cmd_batch.cc cmd_label.cc cmd_track.cc label_flags.cc cmd_segment.cc cmd_track3d.cc cmd_retarget.cc cmd_capture.cc capture_scene.cc cmd_roundtrip.cc cmd_check.cc cmd_view.cc cmd_live.cc mask_run.cc)
target_compile_definitions(geomocap PRIVATE GEOMOCAP_VERSION="${PROJECT_VERSION}"
  GEOMOCAP_SOURCE_RIGS_DIR="${PROJECT_SOURCE_DIR}/rigs"
  GEOMOCAP_INSTALL_RIGS_SUBDIR="${CMAKE_INSTALL_DATADIR}/geomocap/rigs"
  GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(geomocap PRIVATE
  geomocap_cli_common
  geomocap::features geomocap::eval geomocap::io geomocap::media geomocap::synth geomocap::pipeline geomocap::label geomocap::segment geomocap::check geomocap::evaluation geomocap::export_bvh geomocap::export_gltf geomocap::export_assimp geomocap::export_fbx
  CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgproc PkgConfig::httplib geomocap::live geomocap_live_net
  geomocap_warnings geomocap_sanitize)
install(TARGETS geomocap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
