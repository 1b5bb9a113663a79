geomocap_test(segment_test SOURCES segmenter_test.cc gauss_test.cc mask_ops_test.cc LIBS geomocap::segment opencv_imgproc)
target_include_directories(segment_test PRIVATE ${PROJECT_SOURCE_DIR}/src/segment)  # mask_ops.h is private

# Its own binary: it replaces the global allocation functions.
geomocap_test(segment_allocation_test SOURCES allocation_test.cc ../support/counting_allocator.cc LIBS geomocap::segment geomocap::synth opencv_imgproc)
