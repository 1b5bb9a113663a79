geomocap_test(core_test SOURCES status_test.cc atomic_file_test.cc LIBS geomocap::core)
