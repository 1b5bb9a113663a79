geomocap_test(label_test SOURCES intra_test.cc LIBS geomocap::label)
