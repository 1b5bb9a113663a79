# The error metric (thesis 2.3.4, 2.4.4, 3.5) against synth's ground truth. JSON and PNG
# decoding stay private: the public headers carry only plain structs.
geomocap_module(eval
  SOURCES ground_truth.cc track_csv.cc metric.cc oracle.cc report_format.cc
  PUBLIC_DEPS geomocap::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
