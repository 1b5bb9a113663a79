# Plain-text formats shared between stages; deliberately free of OpenCV.
geomocap_module(io
  SOURCES candidates_csv.cc measures_csv.cc
  PUBLIC_DEPS geomocap::core)
