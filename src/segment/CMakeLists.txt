# Silhouette segmentation from colour frames (thesis 1.5.1, 2.2): Walsh-Hadamard blocks, naive
# difference, OpenCV MOG2 / KNN, shadow suppression, clean-up and per-frame reports.
geomocap_module(segment
  SOURCES segmenter.cc wht.cc gauss.cc mask_ops.cc
  PUBLIC_DEPS geomocap::core opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_video)
