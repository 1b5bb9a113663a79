# Exporters: BVH written and read back (our reader; assimp for the real-reader check), every
# rotation order, gimbal lock, presets, bad clips. The real-clip tests read ../shared/data and
# skip with a message without it.
geomocap_test(exporters_test
  SOURCES bvh_writer_test.cc
  LIBS geomocap::export_bvh geomocap::rig assimp::assimp)
