// Collada through assimp's exporter, read back by assimp's importer: the joints are there by
// name, the animation has every frame, and every joint's world position (from the imported
// node tree and keys) equals the clip's forward kinematics on every frame, in metres. Bad
// clips and paths leave nothing; FBX is refused (it has its own writer).
#include "geomocap/exporters/assimp_writer.h"

#include <cmath>
#include <map>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"
#include "assimp_positions.h"
#include "test_clips.h"

namespace geomocap::exporters {
namespace {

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
    const auto got = test_assimp::ImportedPositions(scene, f * clip.frame_time_s);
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

TEST_F(AssimpWriterTest, ColladaReadsBackAsTheSameMotion) {
  const std::vector<std::string> names = ExportJointNames(clip_.skeleton, options_.names, options_.map, true);
  ASSERT_TRUE(WriteAssimpScene(dir_ / "clip.dae", clip_, options_).ok());
  ExpectSameMotion(dir_ / "clip.dae", clip_, names, 1.0, 1e-4);
  // The body comes back skinned to the joints.
  for (const char* file : {"clip.dae"}) {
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
  EXPECT_NE(WriteAssimpScene(dir_ / "empty.dae", empty, options_).message().find("no frames"), std::string::npos);
  EXPECT_NE(WriteAssimpScene(dir_ / "clip.obj", clip_, options_).message().find("must end in .dae"), std::string::npos);
  EXPECT_NE(WriteAssimpScene(dir_ / "clip.fbx", clip_, options_).message().find("WriteFbx"), std::string::npos);
  s = WriteAssimpScene(dir_ / "missing-dir" / "clip.dae", clip_, options_);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("missing-dir"), std::string::npos) << s.message();
  EXPECT_EQ(test::CountFiles(dir_), 0u);
}

}  // namespace
}  // namespace geomocap::exporters
