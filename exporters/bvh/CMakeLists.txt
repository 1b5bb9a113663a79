# BVH export: plain text, the rig module only.
geomocap_module(export_bvh
  SOURCES bvh_writer.cc
  PUBLIC_DEPS geomocap::core geomocap::rig geomocap::export_common)
