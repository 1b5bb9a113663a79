geomocap_test(synth_test SOURCES stick_figure_test.cc noise_test.cc appearance_test.cc
  LIBS geomocap::synth opencv_imgproc opencv_imgcodecs)
