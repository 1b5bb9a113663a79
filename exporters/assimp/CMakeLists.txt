# Collada and FBX through assimp: export of our clips, import of anyone's (for retargeting).
geomocap_module(export_assimp
  SOURCES assimp_writer.cc assimp_reader.cc
  PUBLIC_DEPS geomocap::core geomocap::rig geomocap::export_common
  PRIVATE_DEPS assimp::assimp)
