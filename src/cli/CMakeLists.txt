add_executable(geomocap main.cc cmd_features.cc cmd_eval.cc cmd_synth.cc cmd_batch.cc cmd_label.cc cmd_track.cc cmd_segment.cc cmd_track3d.cc cmd_retarget.cc cmd_capture.cc capture_scene.cc cmd_roundtrip.cc cmd_check.cc cmd_view.cc interrupt.cc mask_run.cc)
target_compile_definitions(geomocap PRIVATE GEOMOCAP_VERSION="${PROJECT_VERSION}"
  GEOMOCAP_SOURCE_RIGS_DIR="${PROJECT_SOURCE_DIR}/rigs"
  GEOMOCAP_INSTALL_RIGS_SUBDIR="${CMAKE_INSTALL_DATADIR}/geomocap/rigs"
  GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(geomocap PRIVATE
  geomocap::features geomocap::eval geomocap::io geomocap::media geomocap::synth geomocap::pipeline geomocap::label geomocap::segment geomocap::export_bvh geomocap::export_gltf geomocap::export_assimp geomocap::export_fbx
  CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgproc
  geomocap_warnings geomocap_sanitize)
install(TARGETS geomocap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
