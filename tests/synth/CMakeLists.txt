geomocap_test(synth_test SOURCES stick_figure_test.cc noise_test.cc appearance_test.cc part_image_test.cc sequence_video_test.cc
  body_test.cc render_test.cc motions_test.cc
  LIBS geomocap::synth geomocap::rig geomocap::media opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
