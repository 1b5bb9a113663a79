geomocap_test(media_test SOURCES image_sequence_test.cc video_test.cc frame_source_test.cc LIBS geomocap::media opencv_imgcodecs opencv_videoio opencv_imgproc)
