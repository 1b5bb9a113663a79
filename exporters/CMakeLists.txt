# Format adapters (BVH, glTF, assimp) arrive with the export work; this is the only place
# tinygltf and assimp will be linked.
