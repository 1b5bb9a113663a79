# Format adapters: the only place tinygltf and assimp are linked (glTF and assimp arrive next).
add_subdirectory(bvh)
