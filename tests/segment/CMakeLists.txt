geomocap_test(segment_test SOURCES segmenter_test.cc LIBS geomocap::segment opencv_imgproc)
