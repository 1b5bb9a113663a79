geomocap_test(io_test SOURCES candidates_csv_test.cc measures_csv_test.cc LIBS geomocap::io)
