# glTF 2.0 export (and the reader the round-trip tests and retargeting use): tinygltf.
geomocap_module(export_gltf
  SOURCES gltf_writer.cc gltf_reader.cc gltf_accessor.cc gltf_keys.cc
  PUBLIC_DEPS geomocap::core geomocap::rig geomocap::export_common
  PRIVATE_DEPS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
target_compile_definitions(geomocap_export_gltf PRIVATE GEOMOCAP_VERSION="${PROJECT_VERSION}")
