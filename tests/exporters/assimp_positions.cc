#include "assimp_positions.h"

#include <cmath>

#include <assimp/scene.h>

namespace geomocap::exporters::test_assimp {
namespace {

// The key of `keys` nearest `seconds`.
template <typename Key>
const Key* Nearest(const Key* keys, unsigned count, double seconds, double ticks_per_second) {
  const Key* best = nullptr;
  for (unsigned k = 0; k < count; ++k) {
    if (best == nullptr || std::abs(keys[k].mTime / ticks_per_second - seconds) < std::abs(best->mTime / ticks_per_second - seconds)) best = &keys[k];
  }
  return best;
}

}  // namespace

std::map<std::string, Eigen::Vector3d> ImportedPositions(const aiScene* scene, double seconds, unsigned animation) {
  std::map<std::string, const aiNodeAnim*> channels;
  double tps = 25.0;
  if (animation < scene->mNumAnimations) {
    const aiAnimation* a = scene->mAnimations[animation];
    tps = a->mTicksPerSecond > 0 ? a->mTicksPerSecond : 25.0;
    for (unsigned c = 0; c < a->mNumChannels; ++c) channels[a->mChannels[c]->mNodeName.C_Str()] = a->mChannels[c];
  }
  std::map<std::string, Eigen::Vector3d> out;
  auto visit = [&](auto&& self, const aiNode* node, const aiMatrix4x4& parent) -> void {
    aiMatrix4x4 local = node->mTransformation;
    if (auto it = channels.find(node->mName.C_Str()); it != channels.end()) {
      aiVector3D s, t;
      aiQuaternion r;
      local.Decompose(s, r, t);
      const aiNodeAnim* na = it->second;
      if (na->mNumPositionKeys > 0) t = Nearest(na->mPositionKeys, na->mNumPositionKeys, seconds, tps)->mValue;
      if (na->mNumRotationKeys > 0) r = Nearest(na->mRotationKeys, na->mNumRotationKeys, seconds, tps)->mValue;
      if (na->mNumScalingKeys > 0) s = Nearest(na->mScalingKeys, na->mNumScalingKeys, seconds, tps)->mValue;
      local = aiMatrix4x4(s, r, t);
    }
    const aiMatrix4x4 world = parent * local;
    out[node->mName.C_Str()] = Eigen::Vector3d(world.a4, world.b4, world.c4);
    for (unsigned c = 0; c < node->mNumChildren; ++c) self(self, node->mChildren[c], world);
  };
  visit(visit, scene->mRootNode, aiMatrix4x4());
  return out;
}

}  // namespace geomocap::exporters::test_assimp
