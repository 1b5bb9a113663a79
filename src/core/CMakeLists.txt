geomocap_module(core
  SOURCES status.cc atomic_file.cc progress.cc temporary_files.cc
  PUBLIC_DEPS Eigen3::Eigen)
