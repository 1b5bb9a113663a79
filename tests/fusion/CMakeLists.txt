geomocap_test(fusion_test SOURCES two_view_test.cc LIBS geomocap::fusion)
