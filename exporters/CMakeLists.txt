# Format adapters: the only place tinygltf and assimp are linked (fbx: our own binary FBX writer).
add_subdirectory(common)
add_subdirectory(bvh)
add_subdirectory(gltf)
add_subdirectory(assimp)
add_subdirectory(fbx)
