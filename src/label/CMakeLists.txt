# Labelling of crucial points (thesis 2.4.3 intra-image); core only, no image library, so the
# classification is tested on plain numbers.
geomocap_module(label
  SOURCES intra.cc
  PUBLIC_DEPS geomocap::core)
