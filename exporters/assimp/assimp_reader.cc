#include "geomocap/exporters/assimp_reader.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/scene.h>
#include <Eigen/Geometry>

namespace geomocap::exporters {
namespace {

struct Trs {
  Eigen::Vector3d t;
  Eigen::Quaterniond r;
  Eigen::Vector3d s;
};

Trs Decompose(const aiMatrix4x4& m) {
  aiVector3D s, t;
  aiQuaternion r;
  m.Decompose(s, r, t);
  return {Eigen::Vector3d(t.x, t.y, t.z), Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized(), Eigen::Vector3d(s.x, s.y, s.z)};
}

template <typename Key>
size_t Bracket(const Key* keys, unsigned count, double t) {
  size_t b = 0;
  while (b < count && keys[b].mTime <= t) ++b;
  return b;
}

Eigen::Vector3d SampleVector(const aiVectorKey* keys, unsigned count, double t, const Eigen::Vector3d& fallback) {
  if (count == 0) return fallback;
  const size_t b = Bracket(keys, count, t);
  if (b == 0) return Eigen::Vector3d(keys[0].mValue.x, keys[0].mValue.y, keys[0].mValue.z);
  if (b >= count) return Eigen::Vector3d(keys[count - 1].mValue.x, keys[count - 1].mValue.y, keys[count - 1].mValue.z);
  const aiVectorKey &ka = keys[b - 1], &kb = keys[b];
  const double u = (t - ka.mTime) / (kb.mTime - ka.mTime);
  return (1 - u) * Eigen::Vector3d(ka.mValue.x, ka.mValue.y, ka.mValue.z) + u * Eigen::Vector3d(kb.mValue.x, kb.mValue.y, kb.mValue.z);
}

Eigen::Quaterniond SampleRotation(const aiQuatKey* keys, unsigned count, double t, const Eigen::Quaterniond& fallback) {
  if (count == 0) return fallback;
  auto q = [](const aiQuaternion& v) { return Eigen::Quaterniond(v.w, v.x, v.y, v.z).normalized(); };
  const size_t b = Bracket(keys, count, t);
  if (b == 0) return q(keys[0].mValue);
  if (b >= count) return q(keys[count - 1].mValue);
  const double u = (t - keys[b - 1].mTime) / (keys[b].mTime - keys[b - 1].mTime);
  return q(keys[b - 1].mValue).slerp(u, q(keys[b].mValue)).normalized();
}

}  // namespace

StatusOr<AssimpClip> ReadAssimpClip(const std::filesystem::path& path, int animation) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFoundError(file + ": no such file");
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  const aiScene* scene = importer.ReadFile(file, 0);
  if (scene == nullptr || scene->mRootNode == nullptr) return DataError(file + ": assimp cannot read it: " + importer.GetErrorString());
  if (animation < 0 || (scene->mNumAnimations > 0 && animation >= static_cast<int>(scene->mNumAnimations))) {
    return DataError(file + ": no animation " + std::to_string(animation) + " (the file has " + std::to_string(scene->mNumAnimations) + ")");
  }
  const aiAnimation* anim = scene->mNumAnimations > 0 ? scene->mAnimations[animation] : nullptr;
  // The nodes the skeleton must hold: bones of the meshes, animated nodes.
  std::set<std::string> wanted;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    for (unsigned b = 0; b < scene->mMeshes[m]->mNumBones; ++b) wanted.insert(scene->mMeshes[m]->mBones[b]->mName.C_Str());
  }
  // Animated cameras and lights are not the skeleton (ProAnimationBank's clips move a camera).
  std::set<std::string> not_bones;
  for (unsigned c = 0; c < scene->mNumCameras; ++c) not_bones.insert(scene->mCameras[c]->mName.C_Str());
  for (unsigned l = 0; l < scene->mNumLights; ++l) not_bones.insert(scene->mLights[l]->mName.C_Str());
  if (anim != nullptr) {
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      if (!not_bones.count(anim->mChannels[c]->mNodeName.C_Str())) wanted.insert(anim->mChannels[c]->mNodeName.C_Str());
    }
  }
  if (wanted.empty()) return DataError(file + ": no bones and no animation: nothing to read as a skeleton");
  // The walks below recurse: the scene's nesting is bounded first, as every skeleton reader's.
  {
    std::vector<std::pair<const aiNode*, int>> stack = {{scene->mRootNode, 1}};
    while (!stack.empty()) {
      const auto [n, depth] = stack.back();
      stack.pop_back();
      if (depth > rig::kMaxSkeletonDepth) {
        return DataError(file + ": node '" + n->mName.C_Str() + "' is nested deeper than " + std::to_string(rig::kMaxSkeletonDepth) + " levels");
      }
      for (unsigned c = 0; c < n->mNumChildren; ++c) stack.emplace_back(n->mChildren[c], depth + 1);
    }
  }
  // The topmost node whose subtree holds every wanted node.
  std::function<int(const aiNode*)> count = [&](const aiNode* n) {
    int k = wanted.count(n->mName.C_Str()) ? 1 : 0;
    for (unsigned c = 0; c < n->mNumChildren; ++c) k += count(n->mChildren[c]);
    return k;
  };
  const int total = count(scene->mRootNode);
  const aiNode* root = scene->mRootNode;
  for (bool descended = true; descended;) {
    descended = false;
    if (wanted.count(root->mName.C_Str())) break;
    for (unsigned c = 0; c < root->mNumChildren; ++c) {
      if (count(root->mChildren[c]) == total) {
        root = root->mChildren[c];
        descended = true;
        break;
      }
    }
  }
  // Its ancestors, folded in with their uniform scale.
  Eigen::Isometry3d above = Eigen::Isometry3d::Identity();
  double scale = 1;
  for (const aiNode* p = root->mParent; p != nullptr; p = p->mParent) {
    const Trs trs = Decompose(p->mTransformation);
    if ((trs.s.array() - trs.s.x()).abs().maxCoeff() > 1e-4 * std::abs(trs.s.x())) {
      return DataError(file + ": node '" + p->mName.C_Str() + "' above the skeleton has a non-uniform scale");
    }
    Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
    a.translate(trs.t);
    a.rotate(trs.r);
    above.translation() *= trs.s.x();
    above = a * above;
    scale *= trs.s.x();
  }
  AssimpClip out;
  rig::Skeleton& s = out.clip.skeleton;
  std::vector<const aiNode*> nodes;
  std::vector<Trs> trs;
  std::set<std::string> names;
  std::function<void(const aiNode*, int)> visit = [&](const aiNode* n, int parent) {
    rig::Joint j;
    j.name = n->mName.C_Str();
    if (j.name.empty() || names.count(j.name)) j.name += "_" + std::to_string(s.joints.size());
    names.insert(j.name);
    j.parent = parent;
    Trs t = Decompose(n->mTransformation);
    if ((t.s - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff() > 1e-4) out.warnings.push_back("node '" + j.name + "' has a scale, which is ignored");
    j.rest_offset = parent < 0 ? Eigen::Vector3d(above * (scale * t.t)) : Eigen::Vector3d(scale * t.t);
    if (parent < 0) t.r = Eigen::Quaterniond(above.rotation()) * t.r;
    const int me = static_cast<int>(s.joints.size());
    s.joints.push_back(j);
    nodes.push_back(n);
    trs.push_back(t);
    for (unsigned c = 0; c < n->mNumChildren; ++c) visit(n->mChildren[c], me);
  };
  visit(root, -1);
  if (s.num_joints() > rig::kMaxSkeletonJoints) {
    return DataError(file + ": a skeleton of " + std::to_string(s.num_joints()) + " joints, more than the " +
                     std::to_string(rig::kMaxSkeletonJoints) + " any skeleton file may hold");
  }
  out.rest.root_translation = s.joints[0].rest_offset;
  for (const Trs& t : trs) out.rest.local_rotations.push_back(t.r);

  std::map<std::string, const aiNodeAnim*> channels;
  if (anim != nullptr) {
    for (unsigned c = 0; c < anim->mNumChannels; ++c) channels[anim->mChannels[c]->mNodeName.C_Str()] = anim->mChannels[c];
  }
  double end = 0, step = 0;
  for (const auto& [name, ch] : channels) {
    if (ch->mNumRotationKeys > 1) step = step == 0 ? ch->mRotationKeys[1].mTime - ch->mRotationKeys[0].mTime : std::min(step, ch->mRotationKeys[1].mTime - ch->mRotationKeys[0].mTime);
    if (ch->mNumRotationKeys > 0) end = std::max(end, ch->mRotationKeys[ch->mNumRotationKeys - 1].mTime);
    if (ch->mNumPositionKeys > 0) end = std::max(end, ch->mPositionKeys[ch->mNumPositionKeys - 1].mTime);
  }
  const double tps = anim != nullptr && anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
  out.animated = anim != nullptr && step > 0;
  out.clip.frame_time_s = out.animated ? step / tps : 1.0 / 30;
  const int frames = out.animated ? static_cast<int>(std::floor(end / step + 1e-6)) + 1 : 1;
  bool moves_joints = false;
  for (size_t j = 1; j < nodes.size(); ++j) {
    const auto it = channels.find(nodes[j]->mName.C_Str());
    moves_joints = moves_joints || (it != channels.end() && it->second->mNumPositionKeys > 1);
  }
  for (int f = 0; f < frames; ++f) {
    const double t = f * step;
    rig::Pose p = out.rest;
    if (moves_joints) {
      p.local_translations.resize(s.joints.size());
      for (size_t j = 0; j < s.joints.size(); ++j) p.local_translations[j] = s.joints[j].rest_offset;
    }
    for (size_t j = 0; j < nodes.size(); ++j) {
      const auto it = channels.find(nodes[j]->mName.C_Str());
      if (it == channels.end()) continue;
      const aiNodeAnim* ch = it->second;
      Eigen::Quaterniond r = SampleRotation(ch->mRotationKeys, ch->mNumRotationKeys, t, trs[j].r);
      Eigen::Vector3d x = scale * SampleVector(ch->mPositionKeys, ch->mNumPositionKeys, t, trs[j].t);
      if (j == 0) {
        r = Eigen::Quaterniond(above.rotation()) * r;
        x = above * x;
        p.root_translation = x;
      } else if (moves_joints) {
        p.local_translations[j] = x;
      }
      p.local_rotations[j] = r;
    }
    if (moves_joints) p.local_translations[0] = p.root_translation;
    out.clip.poses.push_back(std::move(p));
  }
  if (Status st = out.clip.Validate(); !st.ok()) return DataError(file + ": " + st.message());
  return out;
}

}  // namespace geomocap::exporters
