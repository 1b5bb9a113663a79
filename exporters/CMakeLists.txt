# Format adapters: the only place tinygltf and assimp are linked.
add_subdirectory(common)
add_subdirectory(bvh)
add_subdirectory(gltf)
add_subdirectory(assimp)
