// One skeleton in every format: the same clip written as BVH, GLB, FBX and Collada, each read
// back by assimp's importer for that format, has every joint of export_skeleton.h by the same
// name, at the clip's world position (metres), every frame, within a millimetre; the formats
// with rest rotations carry the same bone frames.
#include <cmath>
#include <map>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "assimp_positions.h"
#include "geomocap/exporters/assimp_writer.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/fbx_writer.h"
#include "geomocap/exporters/gltf_writer.h"
#include "support/test_paths.h"
#include "test_clips.h"

namespace geomocap::exporters {
namespace {

// The rest world rotation of every node, by name, from the imported node tree.
std::map<std::string, Eigen::Matrix3d> RestFrames(const aiScene* scene) {
  std::map<std::string, Eigen::Matrix3d> out;
  auto visit = [&](auto&& self, const aiNode* node, const aiMatrix4x4& parent) -> void {
    const aiMatrix4x4 world = parent * node->mTransformation;
    Eigen::Matrix3d r;
    r << world.a1, world.a2, world.a3, world.b1, world.b2, world.b3, world.c1, world.c2, world.c3;
    out[node->mName.C_Str()] = r / std::cbrt(r.determinant());  // the unit's scale taken out
    for (unsigned c = 0; c < node->mNumChildren; ++c) self(self, node->mChildren[c], world);
  };
  visit(visit, scene->mRootNode, aiMatrix4x4());
  return out;
}

TEST(OneSkeleton, AssimpReadsTheSameJointsAtTheSamePlacesInEveryFormat) {
  const rig::RigDefinition rig = test_clips::Vitruvian();
  const rig::BoneMap map = test_clips::VitruvianMap();
  const rig::Clip clip = test_clips::Motion(rig, 40, 13);
  const std::filesystem::path dir = test::MakeTempDir("one_skeleton");
  BvhExportOptions bvh;
  bvh.map = &map;
  ASSERT_TRUE(WriteBvh(dir / "clip.bvh", clip, bvh).ok());
  GltfExportOptions gltf;
  gltf.map = &map;
  ASSERT_TRUE(WriteGltf(dir / "clip.glb", clip, gltf).ok());
  FbxExportOptions fbx;
  fbx.map = &map;
  ASSERT_TRUE(WriteFbx(dir / "clip.fbx", clip, fbx).ok());
  AssimpExportOptions dae;
  dae.map = &map;
  ASSERT_TRUE(WriteAssimpScene(dir / "clip.dae", clip, dae).ok());

  const ExportSkeleton skeleton = MakeExportSkeleton(clip.skeleton, BoneNames::kRetarget, &map);
  ASSERT_EQ(skeleton.size(), 22);
  for (const auto& [file, metres_per_unit] : {std::pair{"clip.bvh", 1.0}, {"clip.glb", 1.0}, {"clip.fbx", 0.01}, {"clip.dae", 1.0}}) {
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile((dir / file).string(), 0);
    ASSERT_NE(scene, nullptr) << file << ": " << importer.GetErrorString();
    ASSERT_GE(scene->mNumAnimations, 1u) << file;
    double worst = 0;
    std::string where;
    for (int f = 0; f < clip.num_frames(); ++f) {
      const auto got = test_assimp::ImportedPositions(scene, f * clip.frame_time_s);
      for (const auto& [name, p] : test_clips::ExportedPositions(skeleton, clip, clip.poses[static_cast<size_t>(f)])) {
        const auto it = got.find(name);
        ASSERT_NE(it, got.end()) << file << ": no joint " << name;
        const double e = (metres_per_unit * it->second - p).norm();
        if (e > worst) worst = e, where = name + " at frame " + std::to_string(f);
      }
    }
    std::printf("%s: the %d joints by name, max distance from the clip %.2g m (%s)\n", file, skeleton.size(), worst, where.c_str());
    EXPECT_LT(worst, 1e-3) << file << " " << where;
    // The bone frames, where the format has rest rotations (a BVH has none: its readers make
    // them from the offsets, as kBlender does).
    if (std::string(file) == "clip.bvh") continue;
    const auto frames = RestFrames(scene);
    for (const ExportJoint& e : skeleton.joints) {
      const Eigen::Matrix3d want = e.frame.toRotationMatrix();
      EXPECT_LT((frames.at(e.name) - want).norm(), 1e-5) << file << " " << e.name;
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::exporters
