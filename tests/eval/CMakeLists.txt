geomocap_test(eval_test
  SOURCES ground_truth_test.cc track_csv_test.cc metric_test.cc oracle_test.cc report_format_test.cc
  LIBS geomocap::eval opencv_imgcodecs nlohmann_json::nlohmann_json)
