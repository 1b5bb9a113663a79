geomocap_test(pipeline_test SOURCES parallel_test.cc LIBS geomocap::pipeline)
