# Binary FBX export: our own encoder of the binary layout (no third-party library).
geomocap_module(export_fbx
  SOURCES fbx_writer.cc fbx_binary.cc
  PUBLIC_DEPS geomocap::core geomocap::rig geomocap::export_common)
target_compile_definitions(geomocap_export_fbx PRIVATE GEOMOCAP_VERSION="${PROJECT_VERSION}")
