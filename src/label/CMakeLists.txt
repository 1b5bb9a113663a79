# Labelling of crucial points: intra-image (thesis 2.4.3), the Bayesian tracker (Chapter 3) and
# the sequence-level labeller;
# core only, no image library, so the classification is tested on plain numbers.
geomocap_module(label
  SOURCES intra.cc bayes.cc sequence.cc profile_json.cc
  PUBLIC_DEPS geomocap::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
