geomocap_module(synth
  SOURCES stick_figure.cc noise.cc appearance.cc part_image.cc contact_sheet.cc
          body.cc camera.cc render.cc motions.cc sequence.cc
  PUBLIC_DEPS geomocap::core geomocap::rig opencv_core
  PRIVATE_DEPS geomocap::media opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
# Procedural motions load rigs/vitruvian.json from here unless SequenceOptions::rig_path says otherwise.
target_compile_definitions(geomocap_synth PRIVATE GEOMOCAP_DEFAULT_RIGS_DIR="${PROJECT_SOURCE_DIR}/rigs")
