geomocap_module(synth
  SOURCES stick_figure.cc
  PUBLIC_DEPS geomocap::core opencv_core
  PRIVATE_DEPS opencv_imgproc)
