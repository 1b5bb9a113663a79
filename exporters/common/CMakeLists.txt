# What every exporter shares: joint names, key reduction, a body mesh for a bare skeleton, the
# confidence sidecar, the check every writer runs on the values it writes.
geomocap_module(export_common
  SOURCES joint_names.cc export_skeleton.cc key_reduction.cc body_mesh.cc confidence_csv.cc export_check.cc
  PUBLIC_DEPS geomocap::core geomocap::rig)
