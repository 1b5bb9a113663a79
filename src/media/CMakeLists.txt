# Image and video input/output through OpenCV's codecs.
find_package(Threads REQUIRED)
geomocap_module(media
  SOURCES image_sequence.cc video.cc frame_source.cc
  PUBLIC_DEPS geomocap::core opencv_core
  PRIVATE_DEPS opencv_imgcodecs opencv_imgproc opencv_videoio Threads::Threads)
