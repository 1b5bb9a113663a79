geomocap_test(label_test SOURCES intra_test.cc bayes_test.cc sequence_test.cc LIBS geomocap::label nlohmann_json::nlohmann_json)
