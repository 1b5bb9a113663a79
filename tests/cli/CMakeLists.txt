geomocap_test(cli_test SOURCES features_cli_test.cc LIBS geomocap::io opencv_imgcodecs)
add_dependencies(cli_test geomocap)
