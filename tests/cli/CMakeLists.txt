geomocap_test(cli_test SOURCES features_cli_test.cc LIBS geomocap::io opencv_imgcodecs)
add_dependencies(cli_test geomocap)
geomocap_test(eval_cli_test SOURCES eval_cli_test.cc LIBS geomocap::eval geomocap::io opencv_imgcodecs nlohmann_json::nlohmann_json)
add_dependencies(eval_cli_test geomocap)
