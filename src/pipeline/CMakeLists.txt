# The thin layer that wires stages together for whole sequences (the CLI's batch commands): the
# only library besides the CLI that sees every stage.
find_package(Threads REQUIRED)
geomocap_module(pipeline
  SOURCES parallel.cc sequence_spec.cc intra_labeller.cc track_labeller.cc pose2d.cc track3d.cc truth_roles.cc pose3d.cc retarget_files.cc capture.cc capture_session.cc capture_report.cc capture_stream.cc capture_overlay.cc roundtrip.cc
  PUBLIC_DEPS geomocap::core geomocap::synth geomocap::features geomocap::eval geomocap::label geomocap::ik geomocap::fusion
    geomocap::retarget geomocap::cleanup geomocap::export_gltf geomocap::export_bvh geomocap::export_assimp geomocap::segment geomocap::media
  PRIVATE_DEPS geomocap::io nlohmann_json::nlohmann_json Threads::Threads opencv_imgcodecs opencv_imgproc)
