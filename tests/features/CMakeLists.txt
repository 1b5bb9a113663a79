geomocap_test(features_test
  SOURCES silhouette_test.cc geodesic_test.cc contour_test.cc hmaxima_test.cc extractor_test.cc
          allocation_test.cc ../support/counting_allocator.cc real_silhouettes_test.cc skeleton_test.cc
  LIBS geomocap::features geomocap::synth geomocap::media opencv_imgproc opencv_imgcodecs)
