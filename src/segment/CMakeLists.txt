# Silhouette segmentation from colour frames (thesis 1.5.1, 2.2): Walsh-Hadamard blocks, naive
# difference, OpenCV MOG2 / KNN, shadow suppression, clean-up and per-frame reports.
geomocap_module(segment
  SOURCES segmenter.cc wht.cc gauss.cc mask_ops.cc
  PUBLIC_DEPS geomocap::core opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_video)
# The per-pixel loops select between distances computed on both sides of a test; under the
# default -ftrapping-math GCC may not compute the unselected side (it could raise an FP
# exception nobody reads), so it keeps the branches and vectorises nothing. Results are the
# same bits: this allows speculation, not reassociation (bench/segment_bench: ChannelDistances).
target_compile_options(geomocap_segment PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math>)
