geomocap_module(synth
  SOURCES stick_figure.cc noise.cc appearance.cc contact_sheet.cc
  PUBLIC_DEPS geomocap::core opencv_core
  PRIVATE_DEPS opencv_imgproc)
