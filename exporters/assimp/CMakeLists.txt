# Collada and FBX export through assimp's exporters.
geomocap_module(export_assimp
  SOURCES assimp_writer.cc
  PUBLIC_DEPS geomocap::core geomocap::rig geomocap::export_common
  PRIVATE_DEPS assimp::assimp)
