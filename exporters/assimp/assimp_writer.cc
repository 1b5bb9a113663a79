#include "geomocap/exporters/assimp_writer.h"
#include "geomocap/exporters/export_check.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include "geomocap/core/atomic_file.h"
#include "geomocap/exporters/export_skeleton.h"

namespace geomocap::exporters {
namespace {

// An aiScene owns everything it points to and frees it with delete / delete[]: every array is
// allocated here with new[], once, at its final size.
template <typename T>
T* NewArray(size_t n) {
  return n == 0 ? nullptr : new T[n];
}

aiMatrix4x4 Transform(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return aiMatrix4x4(static_cast<float>(r(0, 0)), static_cast<float>(r(0, 1)), static_cast<float>(r(0, 2)), static_cast<float>(t.x()),
                     static_cast<float>(r(1, 0)), static_cast<float>(r(1, 1)), static_cast<float>(r(1, 2)), static_cast<float>(t.y()),
                     static_cast<float>(r(2, 0)), static_cast<float>(r(2, 1)), static_cast<float>(r(2, 2)), static_cast<float>(t.z()), 0, 0, 0, 1);
}

struct SceneNodes {
  ExportSkeleton skeleton;      // export_skeleton.h's joints, with their bone frames
  std::vector<aiNode*> nodes;   // per skeleton joint
};

// The skeleton as aiNodes under `root`, in the file's unit (`unit` per metre).
SceneNodes MakeNodes(const rig::Clip& clip, const AssimpExportOptions& options, double unit, aiNode* root) {
  SceneNodes out;
  out.skeleton = MakeExportSkeleton(clip.skeleton, options.names, options.map, options.bone_axes);
  const ExportSkeleton& s = out.skeleton;
  const size_t total = static_cast<size_t>(s.size());
  out.nodes.resize(total);
  for (size_t j = 0; j < total; ++j) {
    out.nodes[j] = new aiNode(s.joints[j].name);
    out.nodes[j]->mTransformation = Transform(s.RestRotation(static_cast<int>(j)), unit * s.RestTranslation(static_cast<int>(j)));
  }
  for (size_t j = 0; j < total; ++j) {
    aiNode* node = out.nodes[j];
    node->mParent = s.joints[j].parent < 0 ? root : out.nodes[static_cast<size_t>(s.joints[j].parent)];
    const std::vector<int>& children = s.children[j];
    node->mNumChildren = static_cast<unsigned>(children.size());
    node->mChildren = NewArray<aiNode*>(children.size());
    for (size_t c = 0; c < children.size(); ++c) node->mChildren[c] = out.nodes[static_cast<size_t>(children[c])];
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
  std::vector<std::vector<aiVertexWeight>> weights(nodes.nodes.size());  // End Site leaves carry none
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
    const ExportJoint& e = nodes.skeleton.joints[j];
    bone->mName = e.name;
    // Mesh space to bone space: the inverse of the rest world transform [R t]: [R^T -R^T t].
    bone->mOffsetMatrix = Transform(e.frame.conjugate(), -(e.frame.conjugate() * (unit * e.rest_world)));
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
    channel->mNodeName = nodes.skeleton.joints[j].name;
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
      const Eigen::Vector3d t =
          unit * nodes.skeleton.FileTranslation(static_cast<int>(j), j == 0 ? pose.root_translation
                                                                           : pose.local_translations.empty() ? s.joints[j].rest_offset : pose.local_translations[j]);
      Eigen::Quaterniond q = nodes.skeleton.FileRotation(static_cast<int>(j), pose.local_rotations[j].normalized());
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

// Blender's Collada importer makes every bone a stub along the armature's +Y, whatever the joint
// matrices say, unless the node carries Blender's own bone extras (its Collada exporter writes
// them): the tail ("tip") relative to the head in armature space, the roll, not connected. Each
// joint <node> of assimp's output gets them, the tail where Blender's BVH importer puts it and
// roll 0 (export_skeleton.h: the frames are Blender's roll-0 frames), so the four importers agree.
// Returns false when the text does not hold the joints as expected.
bool AddBlenderBoneExtras(const ExportSkeleton& skeleton, double unit, std::string* xml) {
  std::map<std::string, const ExportJoint*> joints;
  for (const ExportJoint& e : skeleton.joints) joints[e.name] = &e;
  std::string out;
  out.reserve(xml->size() + 300 * joints.size());
  std::vector<const ExportJoint*> open;  // per open <node>, its joint or null
  size_t done = 0, at = 0, added = 0;
  while ((at = xml->find('<', at)) != std::string::npos) {
    if (xml->compare(at, 6, "<node ") == 0) {
      const size_t end = xml->find('>', at);
      if (end == std::string::npos) return false;
      const std::string tag = xml->substr(at, end - at);
      const size_t name_at = tag.find(" name=\"");
      const ExportJoint* joint = nullptr;
      if (name_at != std::string::npos) {
        const size_t from = name_at + 7, to = tag.find('"', from);
        if (auto it = joints.find(tag.substr(from, to - from)); it != joints.end()) joint = it->second;
      }
      open.push_back(tag.back() == '/' ? nullptr : joint);
      if (tag.back() == '/') open.pop_back();
      at = end + 1;
    } else if (xml->compare(at, 7, "</node>") == 0) {
      if (open.empty()) return false;
      if (const ExportJoint* e = open.back(); e != nullptr) {
        const Eigen::Vector3d tip = unit * e->tail;
        char extra[512];
        std::snprintf(extra, sizeof extra,
                      "<extra><technique profile=\"blender\"><connect sid=\"connect\" type=\"bool\">0</connect>"
                      "<roll sid=\"roll\" type=\"float\">0</roll><tip_x sid=\"tip_x\" type=\"float\">%.9g</tip_x>"
                      "<tip_y sid=\"tip_y\" type=\"float\">%.9g</tip_y><tip_z sid=\"tip_z\" type=\"float\">%.9g</tip_z>"
                      "</technique></extra>",
                      tip.x(), tip.y(), tip.z());
        out.append(*xml, done, at - done);
        out += extra;
        done = at;
        ++added;
      }
      open.pop_back();
      at += 7;
    } else {
      ++at;
    }
  }
  out.append(*xml, done, std::string::npos);
  if (added != joints.size()) return false;
  *xml = std::move(out);
  return true;
}

}  // namespace

Status WriteAssimpScene(const std::filesystem::path& path, const rig::Clip& clip, const AssimpExportOptions& options) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".fbx") return InvalidArgumentError("assimp export: " + path.string() + ": FBX has its own writer (WriteFbx)");
  if (ext != ".dae") return InvalidArgumentError("assimp export: " + path.string() + ": the name must end in .dae");
  if (clip.poses.empty()) return InvalidArgumentError("assimp export: the clip has no frames");
  // Collada declares its unit; assimp writes 1 metre.
  const double unit = 1.0;
  GEOMOCAP_RETURN_IF_ERROR(CheckClipForExport(clip, "Collada", unit, StoredAs::kFloat));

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

  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), "collada");
  if (blob == nullptr) return IoError("assimp export: " + path.string() + ": " + exporter.GetErrorString());
  std::string xml(static_cast<const char*>(blob->data), blob->size);
  if (!AddBlenderBoneExtras(nodes.skeleton, unit, &xml)) {
    return InternalError("assimp export: " + path.string() + ": assimp's Collada does not hold every joint as a <node>");
  }
  return WriteFileAtomically(path, xml).WithContext("assimp export: ");
}

}  // namespace geomocap::exporters
