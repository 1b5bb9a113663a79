// glTF export: what the file holds (read with tinygltf: the skin's inverse bind matrices, the
// body's weights, the animation's times and quaternions), what readers make of it (our reader
// and assimp: world joint positions equal to the clip's forward kinematics on every frame),
// key reduction within its bound, the confidence extras and sidecar, and bad clips refused
// with nothing written. The Khronos validator and three.js check the same files from node
// (tests/js, on the files gltf_samples writes).
#include "geomocap/exporters/gltf_writer.h"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "geomocap/exporters/confidence_csv.h"
#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/exporters/key_reduction.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"
#include "test_clips.h"

namespace geomocap::exporters {
namespace {

using test_clips::Motion;
using test_clips::Vitruvian;
using test_clips::VitruvianMap;

std::vector<Eigen::Vector3d> World(const rig::Skeleton& s, const rig::Pose& pose) {
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  EXPECT_TRUE(rig::ComputeWorldTransforms(s, pose, world));
  std::vector<Eigen::Vector3d> out;
  for (const auto& w : world) out.push_back(w.translation());
  return out;
}

// Largest distance between the two clips' joints (by name) over every frame.
double MaxWorldError(const rig::Clip& want, const rig::Clip& got, const std::vector<std::string>& names) {
  EXPECT_EQ(got.num_frames(), want.num_frames());
  // End Sites come back as leaf joints.
  EXPECT_GE(got.skeleton.num_joints(), want.skeleton.num_joints());
  std::vector<int> index(names.size(), -1);
  for (size_t j = 0; j < names.size(); ++j) index[j] = got.skeleton.FindJoint(names[j]);
  double worst = 0;
  for (int f = 0; f < std::min(want.num_frames(), got.num_frames()); ++f) {
    const auto a = World(want.skeleton, want.poses[static_cast<size_t>(f)]);
    const auto b = World(got.skeleton, got.poses[static_cast<size_t>(f)]);
    for (size_t j = 0; j < names.size(); ++j) {
      EXPECT_GE(index[j], 0) << names[j];
      if (index[j] >= 0) worst = std::max(worst, (a[j] - b[static_cast<size_t>(index[j])]).norm());
    }
  }
  return worst;
}

tinygltf::Model LoadModel(const std::filesystem::path& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool ok = path.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                                             : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  EXPECT_TRUE(ok) << err;
  EXPECT_EQ(warn, "");
  return model;
}

template <typename T>
std::vector<T> Elements(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[static_cast<size_t>(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[static_cast<size_t>(a.bufferView)];
  const size_t count = a.count * static_cast<size_t>(tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type)));
  std::vector<T> out(count);
  EXPECT_EQ(static_cast<size_t>(tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType))), sizeof(T));
  EXPECT_LE(a.byteOffset + count * sizeof(T), v.byteLength);
  std::memcpy(out.data(), m.buffers[0].data.data() + v.byteOffset + a.byteOffset, count * sizeof(T));
  return out;
}

class GltfWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = Vitruvian();
    map_ = VitruvianMap();
    clip_ = Motion(rig_, 90, 5);
    options_.map = &map_;
    dir_ = test::MakeTempDir("gltf_writer");
  }
  rig::RigDefinition rig_;
  rig::BoneMap map_;
  rig::Clip clip_;
  GltfExportOptions options_;
  std::filesystem::path dir_;
};

TEST_F(GltfWriterTest, ReadsBackAsTheSameMotionInBothContainers) {
  const std::vector<std::string> names = ExportJointNames(clip_.skeleton, options_.names, options_.map, true);
  for (const char* file : {"clip.glb", "clip.gltf"}) {
    ASSERT_TRUE(WriteGltf(dir_ / file, clip_, options_).ok());
    auto back = ReadGltfClip(dir_ / file);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_NEAR(back->clip.frame_time_s, clip_.frame_time_s, 1e-6);
    // Float storage: micrometres.
    EXPECT_LT(MaxWorldError(clip_, back->clip, names), 1e-5) << file;
  }
  EXPECT_TRUE(std::filesystem::exists(dir_ / "clip.bin"));
}

TEST_F(GltfWriterTest, NodesSkinAndMeshFollowTheSpec) {
  ASSERT_TRUE(WriteGltf(dir_ / "clip.glb", clip_, options_).ok());
  const tinygltf::Model m = LoadModel(dir_ / "clip.glb");
  const int n = clip_.skeleton.num_joints();
  EXPECT_EQ(m.asset.version, "2.0");
  EXPECT_EQ(m.asset.generator.rfind("geomocap ", 0), 0u);
  EXPECT_TRUE(m.extensionsUsed.empty());
  ASSERT_EQ(static_cast<int>(m.nodes.size()), n + 1);
  std::set<std::string> seen;
  for (const tinygltf::Node& node : m.nodes) {
    EXPECT_TRUE(node.matrix.empty()) << node.name;
    EXPECT_TRUE(seen.insert(node.name).second) << "duplicate " << node.name;
    EXPECT_NE(node.name, "root");
  }
  EXPECT_EQ(m.nodes[0].name, "Hips");
  // The skinned mesh at the scene root, beside the skeleton's root.
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_EQ(m.scenes[0].nodes, (std::vector<int>{0, n}));
  EXPECT_EQ(m.nodes[static_cast<size_t>(n)].skin, 0);

  // inverseBindMatrices: the inverses of the rest world matrices, to float precision; the rest
  // world matrices from the nodes' own TRS (their bone frames) along the hierarchy.
  ASSERT_EQ(m.skins.size(), 1u);
  const std::vector<float> ibm = Elements<float>(m, m.skins[0].inverseBindMatrices);
  ASSERT_EQ(static_cast<int>(ibm.size()), 16 * n);
  std::vector<Eigen::Matrix4d> world(static_cast<size_t>(n), Eigen::Matrix4d::Identity());
  std::vector<int> parent(static_cast<size_t>(n), -1);
  for (int j = 0; j < n; ++j) {
    for (int c : m.nodes[static_cast<size_t>(j)].children) parent[static_cast<size_t>(c)] = j;
  }
  const ExportSkeleton exported = MakeExportSkeleton(clip_.skeleton, options_.names, options_.map);
  for (int j = 0; j < n; ++j) {
    const tinygltf::Node& node = m.nodes[static_cast<size_t>(j)];
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    if (!node.rotation.empty()) {
      local.topLeftCorner<3, 3>() = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).toRotationMatrix();
    }
    if (!node.translation.empty()) local.topRightCorner<3, 1>() = Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]);
    world[static_cast<size_t>(j)] = parent[static_cast<size_t>(j)] < 0 ? local : world[static_cast<size_t>(parent[static_cast<size_t>(j)])] * local;
    Eigen::Matrix4d inv;
    for (int k = 0; k < 16; ++k) inv(k % 4, k / 4) = static_cast<double>(ibm[static_cast<size_t>(16 * j + k)]);
    EXPECT_TRUE((inv * world[static_cast<size_t>(j)]).isIdentity(1e-6)) << "joint " << j;
    // The node's rest frame is the bone frame, its origin the joint's rest position.
    const Eigen::Matrix3d frame = exported.joints[static_cast<size_t>(j)].frame.toRotationMatrix();
    EXPECT_LT((world[static_cast<size_t>(j)].topLeftCorner<3, 3>() - frame).norm(), 1e-9) << "joint " << j;
    EXPECT_LT((world[static_cast<size_t>(j)].topRightCorner<3, 1>() - exported.joints[static_cast<size_t>(j)].rest_world).norm(), 1e-12);
  }

  // The body: 4 joints a vertex, weights summing to 1 in float, POSITION bounds, unit normals.
  ASSERT_EQ(m.meshes.size(), 1u);
  const tinygltf::Primitive& p = m.meshes[0].primitives.at(0);
  const tinygltf::Accessor& pos = m.accessors[static_cast<size_t>(p.attributes.at("POSITION"))];
  ASSERT_EQ(pos.minValues.size(), 3u);
  ASSERT_EQ(pos.maxValues.size(), 3u);
  EXPECT_EQ(m.accessors[static_cast<size_t>(p.attributes.at("JOINTS_0"))].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
  const std::vector<float> positions = Elements<float>(m, p.attributes.at("POSITION"));
  const std::vector<float> normals = Elements<float>(m, p.attributes.at("NORMAL"));
  const std::vector<float> weights = Elements<float>(m, p.attributes.at("WEIGHTS_0"));
  const std::vector<std::uint8_t> joints = Elements<std::uint8_t>(m, p.attributes.at("JOINTS_0"));
  const size_t vertices = pos.count;
  ASSERT_GT(vertices, 500u);
  for (size_t v = 0; v < vertices; ++v) {
    float sum = 0;
    std::set<int> used;
    for (size_t k = 0; k < 4; ++k) {
      const float w = weights[4 * v + k];
      EXPECT_GE(w, 0.0f);
      sum += w;
      EXPECT_LT(joints[4 * v + k], n);
      if (w > 0) {
        EXPECT_TRUE(used.insert(joints[4 * v + k]).second) << "vertex " << v << " names a joint twice";
      }
    }
    EXPECT_NEAR(sum, 1.0f, 2e-7f) << "vertex " << v;
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(positions[3 * v + static_cast<size_t>(c)], static_cast<float>(pos.minValues[static_cast<size_t>(c)]));
      EXPECT_LE(positions[3 * v + static_cast<size_t>(c)], static_cast<float>(pos.maxValues[static_cast<size_t>(c)]));
    }
    EXPECT_NEAR(Eigen::Vector3f(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]).norm(), 1.0f, 1e-6f);
  }
  // A person's size: the body ends at the head top (1.75 m) and stands on the floor, within a
  // centimetre (a capsule's round end would reach a radius past either).
  std::printf("body: %zu vertices, y from %.4f to %.4f m\n", vertices, pos.minValues[1], pos.maxValues[1]);
  EXPECT_NEAR(pos.maxValues[1], 1.75, 0.01);
  EXPECT_NEAR(pos.minValues[1], 0.0, 0.01);
  EXPECT_EQ(m.materials.size(), 1u);
}

TEST_F(GltfWriterTest, AnimationKeysAreExactTimesAndContinuousUnitQuaternions) {
  ASSERT_TRUE(WriteGltf(dir_ / "clip.glb", clip_, options_).ok());
  const tinygltf::Model m = LoadModel(dir_ / "clip.glb");
  ASSERT_EQ(m.animations.size(), 1u);
  const tinygltf::Animation& a = m.animations[0];
  EXPECT_EQ(a.name, "capture");
  // The root's translation and every joint's rotation.
  EXPECT_EQ(static_cast<int>(a.channels.size()), clip_.skeleton.num_joints() + 1);
  for (const tinygltf::AnimationChannel& c : a.channels) {
    const tinygltf::AnimationSampler& s = a.samplers[static_cast<size_t>(c.sampler)];
    EXPECT_EQ(s.interpolation, "LINEAR");
    const tinygltf::Accessor& input = m.accessors[static_cast<size_t>(s.input)];
    ASSERT_EQ(input.minValues.size(), 1u);
    ASSERT_EQ(input.maxValues.size(), 1u);
    const std::vector<float> t = Elements<float>(m, s.input);
    ASSERT_EQ(static_cast<int>(t.size()), clip_.num_frames());
    for (size_t k = 0; k < t.size(); ++k) {
      EXPECT_EQ(t[k], static_cast<float>(static_cast<double>(k) * clip_.frame_time_s));
      if (k > 0) {
        EXPECT_GT(t[k], t[k - 1]);
      }
    }
    EXPECT_EQ(static_cast<float>(input.minValues[0]), t.front());
    EXPECT_EQ(static_cast<float>(input.maxValues[0]), t.back());
    if (c.target_path != "rotation") continue;
    const std::vector<float> q = Elements<float>(m, s.output);
    for (size_t k = 0; k < t.size(); ++k) {
      const Eigen::Vector4f v(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
      EXPECT_NEAR(v.norm(), 1.0f, 1e-6f);
      if (k > 0) {
        EXPECT_GT(v.dot(Eigen::Vector4f(q[4 * k - 4], q[4 * k - 3], q[4 * k - 2], q[4 * k - 1])), 0.0f) << "key " << k;
      }
    }
  }
}

TEST_F(GltfWriterTest, AssimpReadsTheSameJointsFramesAndPositions) {
  ASSERT_TRUE(WriteGltf(dir_ / "clip.glb", clip_, options_).ok());
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile((dir_ / "clip.glb").string(), 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumAnimations, 1u);
  const aiAnimation* anim = scene->mAnimations[0];
  const std::vector<std::string> names = ExportJointNames(clip_.skeleton, options_.names, options_.map, true);
  ASSERT_EQ(anim->mNumChannels, names.size());
  std::map<std::string, const aiNodeAnim*> channel;
  for (unsigned c = 0; c < anim->mNumChannels; ++c) {
    channel[anim->mChannels[c]->mNodeName.C_Str()] = anim->mChannels[c];
    EXPECT_EQ(static_cast<int>(anim->mChannels[c]->mNumRotationKeys), clip_.num_frames());
  }
  ASSERT_EQ(scene->mNumMeshes, 1u);
  EXPECT_EQ(scene->mMeshes[0]->mNumBones, names.size());
  // World positions from assimp's node tree and keys, frame by frame.
  for (int f = 0; f < clip_.num_frames(); f += 7) {
    const std::vector<Eigen::Vector3d> want = World(clip_.skeleton, clip_.poses[static_cast<size_t>(f)]);
    int compared = 0;
    auto visit = [&](auto&& self, const aiNode* node, const aiMatrix4x4& parent) -> void {
      aiMatrix4x4 local = node->mTransformation;
      if (auto it = channel.find(node->mName.C_Str()); it != channel.end()) {
        const aiNodeAnim* na = it->second;
        const aiQuaternion& r = na->mRotationKeys[std::min<unsigned>(static_cast<unsigned>(f), na->mNumRotationKeys - 1)].mValue;
        aiVector3D t = na->mNumPositionKeys > 0 ? na->mPositionKeys[std::min<unsigned>(static_cast<unsigned>(f), na->mNumPositionKeys - 1)].mValue
                                                : aiVector3D(local.a4, local.b4, local.c4);
        local = aiMatrix4x4(aiVector3D(1, 1, 1), r, t);
      }
      const aiMatrix4x4 world = parent * local;
      for (size_t j = 0; j < names.size(); ++j) {
        if (names[j] != node->mName.C_Str()) continue;
        EXPECT_LT((Eigen::Vector3d(world.a4, world.b4, world.c4) - want[j]).norm(), 1e-5) << "frame " << f << " " << names[j];
        ++compared;
      }
      for (unsigned c = 0; c < node->mNumChildren; ++c) self(self, node->mChildren[c], world);
    };
    visit(visit, scene->mRootNode, aiMatrix4x4());
    EXPECT_EQ(compared, static_cast<int>(names.size())) << "frame " << f;
  }
}

TEST_F(GltfWriterTest, KeyReductionStaysWithinItsBoundAndShrinksTheFile) {
  GltfFile full, reduced;
  ASSERT_TRUE(WriteGltf(dir_ / "full.glb", clip_, options_, &full).ok());
  GltfExportOptions o = options_;
  o.rotation_tolerance_deg = 0.5;
  o.translation_tolerance_m = 0.002;
  ASSERT_TRUE(WriteGltf(dir_ / "reduced.glb", clip_, o, &reduced).ok());
  EXPECT_EQ(full.keys, full.keys_every_frame);
  EXPECT_EQ(reduced.keys_every_frame, full.keys);
  EXPECT_LT(reduced.keys, full.keys / 2);
  EXPECT_LT(reduced.main.size(), full.main.size());
  auto back = ReadGltfClip(dir_ / "reduced.glb", {.frame_rate_hz = clip_.frame_rate_hz()});
  ASSERT_TRUE(back.ok()) << back.status().message();
  const double error = MaxWorldError(clip_, back->clip, ExportJointNames(clip_.skeleton, o.names, o.map, true));
  std::printf("key reduction 0.5 deg / 2 mm: %ld -> %ld keys, %zu -> %zu bytes, max joint error %.1f mm\n", full.keys,
              reduced.keys, full.main.size(), reduced.main.size(), 1000 * error);
  // 0.5 degree at each of up to 8 joints of a chain ~0.8 m long: under 3 cm at a hand tip.
  EXPECT_LT(error, 0.03);
  EXPECT_GT(error, 0.0);
}

TEST(KeyReduction, KeepsEndsAndCorners) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i <= 20; ++i) v.emplace_back(i <= 10 ? i : 20 - i, 0, 0);  // a tent: up, then down
  EXPECT_EQ(ReduceVectorKeys(v, 1e-9), (std::vector<int>{0, 10, 20}));
  EXPECT_EQ(ReduceVectorKeys(v, 0).size(), v.size());
  EXPECT_EQ(ReduceVectorKeys(std::span<const Eigen::Vector3d>(v.data(), 1), 1.0), (std::vector<int>{0}));
  std::vector<Eigen::Quaterniond> q;
  for (int i = 0; i <= 20; ++i) q.emplace_back(Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitY()));
  // Uniform rotation about one axis is exactly a slerp: two keys. Sign flips change nothing.
  q[7].coeffs() = -q[7].coeffs();
  EXPECT_EQ(ReduceRotationKeys(q, 1e-6), (std::vector<int>{0, 20}));
  q[12] = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * 12 + 0.1, Eigen::Vector3d::UnitY()));
  const std::vector<int> keys = ReduceRotationKeys(q, 1e-3);
  EXPECT_NE(std::find(keys.begin(), keys.end(), 12), keys.end());
}

TEST_F(GltfWriterTest, ConfidenceGoesToExtrasAndTheSidecar) {
  clip_.confidence.assign(static_cast<size_t>(clip_.num_frames() * clip_.skeleton.num_joints()), 1.0f);
  clip_.confidence[3] = 0.5f;  // frame 0, joint 3
  clip_.confidence[static_cast<size_t>(clip_.skeleton.num_joints()) * 2 + 1] = 0.2f;  // frame 2, joint 1
  ASSERT_TRUE(WriteGltf(dir_ / "clip.glb", clip_, options_).ok());
  const tinygltf::Model m = LoadModel(dir_ / "clip.glb");
  const tinygltf::Value& c = m.animations[0].extras.Get("geomocap").Get("confidence");
  ASSERT_TRUE(c.IsObject());
  const std::vector<std::string> names = ExportJointNames(clip_.skeleton, options_.names, options_.map, true);
  ASSERT_EQ(c.Get("joints").ArrayLen(), names.size());
  EXPECT_EQ(c.Get("joints").Get(3).Get<std::string>(), names[3]);
  ASSERT_EQ(static_cast<int>(c.Get("frames").ArrayLen()), clip_.num_frames());
  EXPECT_DOUBLE_EQ(c.Get("frames").Get(0).Get(3).GetNumberAsDouble(), 0.5);
  EXPECT_DOUBLE_EQ(c.Get("frames").Get(2).Get(1).GetNumberAsDouble(), 0.2);
  EXPECT_DOUBLE_EQ(c.Get("frames").Get(2).Get(2).GetNumberAsDouble(), 1.0);

  ASSERT_TRUE(WriteConfidenceCsv(dir_ / "clip.confidence.csv", clip_, names).ok());
  std::ifstream csv(dir_ / "clip.confidence.csv");
  std::string header, row0;
  std::getline(csv, header);
  std::getline(csv, row0);
  EXPECT_EQ(header.rfind("frame,time_s,Hips,", 0), 0u);
  EXPECT_EQ(row0.rfind("0,0.000000,1.000,1.000,1.000,0.500,", 0), 0u) << row0;
  // A clip without confidence has no extras and no sidecar.
  clip_.confidence.clear();
  EXPECT_FALSE(WriteConfidenceCsv(dir_ / "none.csv", clip_, names).ok());
  EXPECT_FALSE(std::filesystem::exists(dir_ / "none.csv"));
}

TEST_F(GltfWriterTest, NamesAreUniqueSafeAndNeverRoot) {
  rig::Clip clip = clip_;
  clip.skeleton.joints[0].name = "root";
  clip.skeleton.joints[1].name = "mixamorig:Spine";
  clip.skeleton.joints[2].name = "mixamorig.Spine";  // the same once sanitised
  GltfExportOptions o;
  o.names = BoneNames::kRig;
  ASSERT_TRUE(WriteGltf(dir_ / "names.glb", clip, o).ok());
  const tinygltf::Model m = LoadModel(dir_ / "names.glb");
  EXPECT_EQ(m.nodes[0].name, "root_joint");
  EXPECT_EQ(m.nodes[1].name, "mixamorig_Spine");
  EXPECT_EQ(m.nodes[2].name, "mixamorig_Spine_2");
}

TEST_F(GltfWriterTest, PerJointTranslationsAndRealClipsRoundTrip) {
  std::vector<std::filesystem::path> files = {test::SourceDir() / "tests/data/bvh/six_channels.bvh",
                                              test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh"};
  if (!test::SharedDataDir().empty()) {
    for (const char* f : {"mocap/cmu/cmu_01_01.bvh", "mocap/bandai-namco/dataset-1_kick_normal_001.bvh"}) files.push_back(test::SharedDataDir() / f);
  } else {
    std::printf("../shared/data is absent: only the committed clips are round-tripped\n");
  }
  for (const auto& path : files) {
    auto in = rig::ReadBvh(path);
    ASSERT_TRUE(in.ok()) << in.status().message();
    // In metres, for float precision to mean the same everywhere (CMU: ~5.6 cm a unit; the
    // others: centimetres).
    const double to_m = path.string().find("cmu") != std::string::npos ? 0.056444 : 0.01;
    test_clips::Scale(&in->clip, to_m);
    GltfExportOptions o;
    o.names = BoneNames::kRig;
    ASSERT_TRUE(WriteGltf(dir_ / "real.glb", in->clip, o).ok()) << path;
    auto back = ReadGltfClip(dir_ / "real.glb", {.frame_rate_hz = in->clip.frame_rate_hz()});
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_LT(MaxWorldError(in->clip, back->clip, ExportJointNames(in->clip.skeleton, o.names, nullptr, true)), 2e-5) << path;
  }
}

TEST_F(GltfWriterTest, BadClipsAndPathsAreRefusedAndLeaveNothing) {
  auto refused = [&](const rig::Clip& clip, const std::filesystem::path& path, const std::string& says) {
    const Status s = WriteGltf(path, clip, options_);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find(says), std::string::npos) << s.message();
    EXPECT_FALSE(std::filesystem::exists(path)) << path;
  };
  rig::Clip nan = clip_;
  nan.poses[4].root_translation.x() = std::nan("");
  refused(nan, dir_ / "nan.glb", "frame 4");
  rig::Clip empty = clip_;
  empty.poses.clear();
  refused(empty, dir_ / "empty.glb", "no frames");
  rig::Clip duplicate = clip_;
  duplicate.skeleton.joints[5].name = duplicate.skeleton.joints[4].name;
  refused(duplicate, dir_ / "dup.glb", duplicate.skeleton.joints[4].name);
  rig::Clip bad_confidence = clip_;
  bad_confidence.confidence.assign(static_cast<size_t>(clip_.num_frames() * clip_.skeleton.num_joints()), 1.5f);
  refused(bad_confidence, dir_ / "conf.glb", "outside [0, 1]");
  refused(clip_, dir_ / "clip.fbx", ".glb or .gltf");
  refused(clip_, dir_ / "missing_dir" / "clip.glb", "missing_dir");
  refused(nan, dir_ / "nan.gltf", "frame 4");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "nan.bin"));
  // Nothing else was left behind (no temporary files).
  EXPECT_EQ(test::CountFiles(dir_), 0u);
}

TEST(GltfReader, BadFilesGetErrorsNamingThem) {
  const auto dir = test::MakeTempDir("gltf_reader");
  auto missing = ReadGltfClip(dir / "none.glb");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("none.glb"), std::string::npos);
  std::ofstream(dir / "junk.glb") << "glTF this is not";
  auto junk = ReadGltfClip(dir / "junk.glb");
  ASSERT_FALSE(junk.ok());
  EXPECT_NE(junk.status().message().find("junk.glb"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::exporters
