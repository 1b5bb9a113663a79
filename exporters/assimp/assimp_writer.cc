#include "geomocap/exporters/assimp_writer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <memory>
#include <set>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include "geomocap/core/atomic_file.h"

namespace geomocap::exporters {
namespace {

// An aiScene owns everything it points to and frees it with delete / delete[]: every array is
// allocated here with new[], once, at its final size.
template <typename T>
T* NewArray(size_t n) {
  return n == 0 ? nullptr : new T[n];
}

aiMatrix4x4 Translation(const Eigen::Vector3d& t) {
  aiMatrix4x4 m;
  aiMatrix4x4::Translation(aiVector3D(static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z())), m);
  return m;
}

struct SceneNodes {
  std::vector<aiNode*> nodes;                // joints, then End Sites
  std::vector<std::string> names;            // per node
  std::vector<Eigen::Vector3d> rest_world;   // per node, in the file's unit
};

// The skeleton as aiNodes under `root`, in the file's unit (`unit` per metre).
SceneNodes MakeNodes(const rig::Clip& clip, const AssimpExportOptions& options, double unit, aiNode* root) {
  const rig::Skeleton& s = clip.skeleton;
  const size_t n = s.joints.size();
  SceneNodes out;
  out.names = ExportJointNames(s, options.names, options.map, true);
  std::set<std::string> used(out.names.begin(), out.names.end());
  std::vector<int> parent;
  std::vector<Eigen::Vector3d> offset;
  for (size_t j = 0; j < n; ++j) {
    parent.push_back(s.joints[j].parent);
    offset.push_back(unit * s.joints[j].rest_offset);
  }
  for (size_t j = 0; j < n; ++j) {
    if (!s.joints[j].end_site) continue;
    std::string name = out.names[j] + "_End";
    for (int k = 2; used.count(name); ++k) name = out.names[j] + "_End_" + std::to_string(k);
    used.insert(name);
    out.names.push_back(name);
    parent.push_back(static_cast<int>(j));
    offset.push_back(unit * *s.joints[j].end_site);
  }
  const size_t total = out.names.size();
  std::vector<std::vector<size_t>> children(total);
  for (size_t j = 1; j < total; ++j) children[static_cast<size_t>(parent[j])].push_back(j);
  out.nodes.resize(total);
  out.rest_world.resize(total);
  for (size_t j = 0; j < total; ++j) {
    out.nodes[j] = new aiNode(out.names[j]);
    out.nodes[j]->mTransformation = Translation(offset[j]);
    out.rest_world[j] = (parent[j] < 0 ? Eigen::Vector3d::Zero() : out.rest_world[static_cast<size_t>(parent[j])]) + offset[j];
  }
  for (size_t j = 0; j < total; ++j) {
    aiNode* node = out.nodes[j];
    node->mParent = parent[j] < 0 ? root : out.nodes[static_cast<size_t>(parent[j])];
    node->mNumChildren = static_cast<unsigned>(children[j].size());
    node->mChildren = NewArray<aiNode*>(children[j].size());
    for (size_t c = 0; c < children[j].size(); ++c) node->mChildren[c] = out.nodes[children[j][c]];
  }
  return out;
}

aiMesh* MakeMesh(const rig::Clip& clip, const AssimpExportOptions& options, const SceneNodes& nodes, double unit) {
  const BodyMesh body = MakeCapsuleBody(clip.skeleton, options.map, options.mesh);
  if (body.positions.empty()) return nullptr;
  auto* mesh = new aiMesh;
  mesh->mName = "body";
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mMaterialIndex = 0;
  const size_t vertices = body.positions.size();
  mesh->mNumVertices = static_cast<unsigned>(vertices);
  mesh->mVertices = NewArray<aiVector3D>(vertices);
  mesh->mNormals = NewArray<aiVector3D>(vertices);
  for (size_t v = 0; v < vertices; ++v) {
    const Eigen::Vector3f p = static_cast<float>(unit) * body.positions[v];
    mesh->mVertices[v] = aiVector3D(p.x(), p.y(), p.z());
    mesh->mNormals[v] = aiVector3D(body.normals[v].x(), body.normals[v].y(), body.normals[v].z());
  }
  const size_t faces = body.indices.size() / 3;
  mesh->mNumFaces = static_cast<unsigned>(faces);
  mesh->mFaces = NewArray<aiFace>(faces);
  for (size_t f = 0; f < faces; ++f) {
    mesh->mFaces[f].mNumIndices = 3;
    mesh->mFaces[f].mIndices = new unsigned[3]{body.indices[3 * f], body.indices[3 * f + 1], body.indices[3 * f + 2]};
  }
  // One bone per skeleton node that carries weight (readers drop weightless bones anyway).
  std::vector<std::vector<aiVertexWeight>> weights(nodes.nodes.size());
  for (size_t v = 0; v < vertices; ++v) {
    for (size_t k = 0; k < 4; ++k) {
      if (body.weights[v][k] > 0) weights[body.joints[v][k]].emplace_back(static_cast<unsigned>(v), body.weights[v][k]);
    }
  }
  const auto bones = static_cast<size_t>(std::count_if(weights.begin(), weights.end(), [](const auto& w) { return !w.empty(); }));
  mesh->mNumBones = static_cast<unsigned>(bones);
  mesh->mBones = NewArray<aiBone*>(bones);
  size_t b = 0;
  for (size_t j = 0; j < weights.size(); ++j) {
    if (weights[j].empty()) continue;
    auto* bone = new aiBone;
    bone->mName = nodes.names[j];
    // Mesh space to bone space: the inverse of the rest world transform, a pure translation.
    bone->mOffsetMatrix = Translation(-nodes.rest_world[j]);
    bone->mNumWeights = static_cast<unsigned>(weights[j].size());
    bone->mWeights = NewArray<aiVertexWeight>(weights[j].size());
    std::copy(weights[j].begin(), weights[j].end(), bone->mWeights);
    mesh->mBones[b++] = bone;
  }
  return mesh;
}

aiAnimation* MakeAnimation(const rig::Clip& clip, const AssimpExportOptions& options, const SceneNodes& nodes, double unit) {
  const rig::Skeleton& s = clip.skeleton;
  const size_t n = s.joints.size();
  const size_t frames = clip.poses.size();
  auto* animation = new aiAnimation;
  animation->mName = options.animation_name;
  // A tick a second: assimp's Collada writer takes key times in ticks for seconds, whatever
  // the rate.
  animation->mTicksPerSecond = 1;
  animation->mDuration = clip.duration_s();
  animation->mNumChannels = static_cast<unsigned>(n);
  animation->mChannels = NewArray<aiNodeAnim*>(n);
  for (size_t j = 0; j < n; ++j) {
    auto* channel = new aiNodeAnim;
    channel->mNodeName = nodes.names[j];
    // As many scaling keys as the others: assimp's Collada exporter skips the key data of a
    // channel whose three key counts differ (and still writes its sampler, which then names
    // sources that are not there).
    channel->mNumPositionKeys = channel->mNumRotationKeys = channel->mNumScalingKeys = static_cast<unsigned>(frames);
    channel->mPositionKeys = NewArray<aiVectorKey>(frames);
    channel->mRotationKeys = NewArray<aiQuatKey>(frames);
    channel->mScalingKeys = NewArray<aiVectorKey>(frames);
    Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
    for (size_t f = 0; f < frames; ++f) {
      const rig::Pose& pose = clip.poses[f];
      const Eigen::Vector3d t = unit * (j == 0 ? pose.root_translation : pose.local_translations.empty() ? s.joints[j].rest_offset : pose.local_translations[j]);
      Eigen::Quaterniond q = pose.local_rotations[j].normalized();
      if (f > 0 && previous.dot(q) < 0) q.coeffs() = -q.coeffs();  // neighbours in one hemisphere
      previous = q;
      const double time = static_cast<double>(f) * clip.frame_time_s;
      channel->mPositionKeys[f] = aiVectorKey(time, aiVector3D(static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z())));
      channel->mRotationKeys[f] = aiQuatKey(time, aiQuaternion(static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())));
      channel->mScalingKeys[f] = aiVectorKey(time, aiVector3D(1, 1, 1));
    }
    animation->mChannels[j] = channel;
  }
  return animation;
}

}  // namespace

Status WriteAssimpScene(const std::filesystem::path& path, const rig::Clip& clip, const AssimpExportOptions& options) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".fbx") return InvalidArgumentError("assimp export: " + path.string() + ": FBX has its own writer (WriteFbx)");
  if (ext != ".dae") return InvalidArgumentError("assimp export: " + path.string() + ": the name must end in .dae");
  if (Status s = clip.Validate(); !s.ok()) return InvalidArgumentError("assimp export: " + s.message());
  if (clip.poses.empty()) return InvalidArgumentError("assimp export: the clip has no frames");
  // Collada declares its unit; assimp writes 1 metre.
  const double unit = 1.0;

  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("Scene");
  const SceneNodes nodes = MakeNodes(clip, options, unit, scene->mRootNode);
  aiMesh* mesh = options.body_mesh ? MakeMesh(clip, options, nodes, unit) : nullptr;
  aiNode* body = nullptr;
  if (mesh != nullptr) {
    body = new aiNode("body");
    body->mParent = scene->mRootNode;
    body->mNumMeshes = 1;
    body->mMeshes = new unsigned[1]{0};
    scene->mNumMeshes = 1;
    scene->mMeshes = new aiMesh*[1]{mesh};
  }
  scene->mRootNode->mNumChildren = body != nullptr ? 2 : 1;
  scene->mRootNode->mChildren = new aiNode*[2]{nodes.nodes[0], body};
  // Every exporter expects a material, mesh or not.
  auto* material = new aiMaterial;
  const aiString name("body");
  material->AddProperty(&name, AI_MATKEY_NAME);
  const aiColor3D colour(0.80f, 0.62f, 0.50f);
  material->AddProperty(&colour, 1, AI_MATKEY_COLOR_DIFFUSE);
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial*[1]{material};
  scene->mNumAnimations = 1;
  scene->mAnimations = new aiAnimation*[1]{MakeAnimation(clip, options, nodes, unit)};

  const std::filesystem::path temp = TemporaryPathFor(path);
  Assimp::Exporter exporter;
  if (exporter.Export(scene.get(), "collada", temp.string()) != aiReturn_SUCCESS) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return IoError("assimp export: " + path.string() + ": " + exporter.GetErrorString());
  }
  return CommitTemporary(temp, path).WithContext("assimp export: ");
}

}  // namespace geomocap::exporters
