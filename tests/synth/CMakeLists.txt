geomocap_test(synth_test SOURCES stick_figure_test.cc noise_test.cc appearance_test.cc
  body_test.cc render_test.cc motions_test.cc
  LIBS geomocap::synth geomocap::rig opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
