geomocap_module(features
  SOURCES silhouette.cc geodesic.cc contour.cc hmaxima.cc extractor.cc debug_draw.cc skeleton.cc torso.cc
  PUBLIC_DEPS geomocap::core opencv_core
  PRIVATE_DEPS opencv_imgproc)
