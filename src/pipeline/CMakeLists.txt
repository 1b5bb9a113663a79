# The thin layer that wires stages together for whole sequences (the CLI's batch commands).
find_package(Threads REQUIRED)
geomocap_module(pipeline
  SOURCES parallel.cc
  PUBLIC_DEPS geomocap::core
  PRIVATE_DEPS Threads::Threads)
