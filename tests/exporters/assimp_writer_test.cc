// Collada and FBX through assimp's exporters, read back by assimp's importers: the joints are
// there by name, the animation has every frame, and every joint's world position (from the
// imported node tree and keys) equals the clip's forward kinematics on every frame, in the
// file's unit (metres for .dae, centimetres for .fbx). Bad clips and paths leave nothing.
#include "geomocap/exporters/assimp_writer.h"

#include <cmath>
#include <map>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"
#include "test_clips.h"

namespace geomocap::exporters {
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

// World positions of every node at `seconds`, by name: each node's transform with its
// channel's keys (where it has them) replacing the default's translation, rotation, scale.
std::map<std::string, Eigen::Vector3d> ImportedPositions(const aiScene* scene, double seconds) {
  const aiAnimation* a = scene->mAnimations[0];
  const double tps = a->mTicksPerSecond > 0 ? a->mTicksPerSecond : 25.0;
  std::map<std::string, const aiNodeAnim*> channels;
  for (unsigned c = 0; c < a->mNumChannels; ++c) channels[a->mChannels[c]->mNodeName.C_Str()] = a->mChannels[c];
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

// Every joint's world position within `tolerance` (file units) of the clip's, every frame.
void ExpectSameMotion(const std::filesystem::path& file, const rig::Clip& clip, const std::vector<std::string>& names, double unit,
                      double tolerance) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(file.string(), 0);
  ASSERT_NE(scene, nullptr) << file << ": " << importer.GetErrorString();
  ASSERT_GE(scene->mNumAnimations, 1u) << file;
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  double worst = 0;
  std::string where;
  for (int f = 0; f < clip.num_frames(); ++f) {
    ASSERT_TRUE(rig::ComputeWorldTransforms(clip.skeleton, clip.poses[static_cast<size_t>(f)], world));
    const auto got = ImportedPositions(scene, f * clip.frame_time_s);
    for (size_t j = 0; j < names.size(); ++j) {
      const auto it = got.find(names[j]);
      ASSERT_NE(it, got.end()) << file << ": no node " << names[j];
      const double e = (it->second - unit * world[j].translation()).norm();
      if (e > worst) {
        worst = e;
        where = names[j] + " at frame " + std::to_string(f);
      }
    }
  }
  std::printf("%s: %d frames, %zu joints, max joint error %.2g (file units, %s)\n", file.filename().c_str(), clip.num_frames(),
              names.size(), worst, where.c_str());
  EXPECT_LT(worst, tolerance) << file;
}

class AssimpWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = test_clips::Vitruvian();
    map_ = test_clips::VitruvianMap();
    clip_ = test_clips::Motion(rig_, 40, 11);
    options_.map = &map_;
    dir_ = test::MakeTempDir("assimp_writer");
  }
  rig::RigDefinition rig_;
  rig::BoneMap map_;
  rig::Clip clip_;
  AssimpExportOptions options_;
  std::filesystem::path dir_;
};

TEST_F(AssimpWriterTest, ColladaAndFbxReadBackAsTheSameMotion) {
  const std::vector<std::string> names = ExportJointNames(clip_.skeleton, options_.names, options_.map, true);
  ASSERT_TRUE(WriteAssimpScene(dir_ / "clip.dae", clip_, options_).ok());
  ExpectSameMotion(dir_ / "clip.dae", clip_, names, 1.0, 1e-4);
  ASSERT_TRUE(WriteAssimpScene(dir_ / "clip.fbx", clip_, options_).ok());
  ExpectSameMotion(dir_ / "clip.fbx", clip_, names, 100.0, 1e-2);
  // The body comes back skinned to the joints.
  for (const char* file : {"clip.dae", "clip.fbx"}) {
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile((dir_ / file).string(), 0);
    ASSERT_NE(scene, nullptr);
    ASSERT_GE(scene->mNumMeshes, 1u) << file;
    EXPECT_GT(scene->mMeshes[0]->mNumVertices, 500u) << file;
    EXPECT_GE(scene->mMeshes[0]->mNumBones, 15u) << file;
  }
}

TEST_F(AssimpWriterTest, RealClipReadsBack) {
  auto in = rig::ReadBvh(test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh");
  ASSERT_TRUE(in.ok()) << in.status().message();
  test_clips::Scale(&in->clip, 0.056444);  // CMU units to metres
  AssimpExportOptions o;
  o.names = BoneNames::kRig;
  ASSERT_TRUE(WriteAssimpScene(dir_ / "cmu.dae", in->clip, o).ok());
  ExpectSameMotion(dir_ / "cmu.dae", in->clip, ExportJointNames(in->clip.skeleton, o.names, nullptr, true), 1.0, 1e-4);
}

TEST_F(AssimpWriterTest, BadClipsAndPathsLeaveNothing) {
  rig::Clip nan = clip_;
  nan.poses[2].local_rotations[3].w() = std::nan("");
  Status s = WriteAssimpScene(dir_ / "nan.dae", nan, options_);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("frame 2"), std::string::npos) << s.message();
  rig::Clip empty = clip_;
  empty.poses.clear();
  EXPECT_NE(WriteAssimpScene(dir_ / "empty.fbx", empty, options_).message().find("no frames"), std::string::npos);
  EXPECT_NE(WriteAssimpScene(dir_ / "clip.obj", clip_, options_).message().find(".dae or .fbx"), std::string::npos);
  s = WriteAssimpScene(dir_ / "missing-dir" / "clip.dae", clip_, options_);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("missing-dir"), std::string::npos) << s.message();
  EXPECT_EQ(test::CountFiles(dir_), 0u);
}

}  // namespace
}  // namespace geomocap::exporters
