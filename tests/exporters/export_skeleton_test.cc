// The one skeleton every writer writes: names and leaf joints, bone frames as Blender's BVH
// importer builds them (checked against the importer's rule, worked by hand for the vitruvian
// rig), and file transforms that leave every joint's world position where the clip puts it.
#include "geomocap/exporters/export_skeleton.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"
#include "test_clips.h"

namespace geomocap::exporters {
namespace {

// Rotations compare sign-agnostically.
double AngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b) * 180 / M_PI; }

TEST(ExportSkeleton, RollZeroFrameTakesYOntoTheBoneLikeBlender) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d d(n(rng), n(rng), n(rng));
    const Eigen::Matrix3d m = BlenderRollZeroFrame(d).toRotationMatrix();
    EXPECT_LT((m.col(1) - d.normalized()).norm(), 1e-12);
    // Roll 0 is the shortest turn: its axis is perpendicular to Y (the frame's X and Z axes
    // stay in the plane of Y and d's neighbours: no twist about the bone).
    const Eigen::AngleAxisd aa(BlenderRollZeroFrame(d));
    if (aa.angle() > 1e-6) {
      EXPECT_LT(std::abs(aa.axis().y()), 1e-9);
    }
    EXPECT_NEAR(m.determinant(), 1, 1e-12);
  }
  // Straight down: the half turn about Z (Blender's special case), not about X.
  EXPECT_LT(AngleDeg(BlenderRollZeroFrame(-Eigen::Vector3d::UnitY()), Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))), 1e-9);
  EXPECT_LT(AngleDeg(BlenderRollZeroFrame(Eigen::Vector3d::UnitY()), Eigen::Quaterniond::Identity()), 1e-9);
  EXPECT_LT(AngleDeg(BlenderRollZeroFrame(Eigen::Vector3d::Zero()), Eigen::Quaterniond::Identity()), 1e-9);
  // The arm along +X: a quarter turn about -Z; its Z axis stays the world's Z, its X axis points
  // down.
  EXPECT_LT((BlenderRollZeroFrame(Eigen::Vector3d::UnitX()).toRotationMatrix().col(0) + Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((BlenderRollZeroFrame(Eigen::Vector3d::UnitX()).toRotationMatrix().col(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(ExportSkeleton, VitruvianNamesLeavesAndFrames) {
  const rig::RigDefinition rig = test_clips::Vitruvian();
  const rig::BoneMap map = test_clips::VitruvianMap();
  const ExportSkeleton s = MakeExportSkeleton(rig.skeleton, BoneNames::kRetarget, &map);
  ASSERT_EQ(s.size(), 22);  // the rig's joints; its tips are leaf joints already, no End Sites
  auto find = [&](const std::string& name) {
    for (int j = 0; j < s.size(); ++j) {
      if (s.joints[static_cast<size_t>(j)].name == name) return j;
    }
    ADD_FAILURE() << "no joint " << name;
    return 0;
  };
  for (const char* leaf : {"HeadTop_End", "LeftHandTip_End", "RightHandTip_End", "LeftToe_End", "RightToe_End"}) {
    EXPECT_TRUE(s.children[static_cast<size_t>(find(leaf))].empty()) << leaf;
    // A leaf points up, as Blender's BVH importer points a bone whose End Site has no length.
    EXPECT_LT(AngleDeg(s.joints[static_cast<size_t>(find(leaf))].frame, Eigen::Quaterniond::Identity()), 1e-9) << leaf;
  }
  // The hips' children (spine up, legs down either side) average to nothing: the bone points up.
  EXPECT_LT(AngleDeg(s.joints[static_cast<size_t>(find("Hips"))].frame, Eigen::Quaterniond::Identity()), 1e-9);
  // The chest's (neck, two shoulders) average upward.
  EXPECT_LT(AngleDeg(s.joints[static_cast<size_t>(find("Spine1"))].frame, Eigen::Quaterniond::Identity()), 1e-9);
  EXPECT_LT((s.joints[static_cast<size_t>(find("LeftArm"))].frame * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((s.joints[static_cast<size_t>(find("RightForeArm"))].frame * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT(AngleDeg(s.joints[static_cast<size_t>(find("LeftUpLeg"))].frame, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))), 1e-9);
  // The foot points at the toe.
  const Eigen::Vector3d toe = s.joints[static_cast<size_t>(find("LeftToe_End"))].offset.normalized();
  EXPECT_LT((s.joints[static_cast<size_t>(find("LeftFoot"))].frame * Eigen::Vector3d::UnitY() - toe).norm(), 1e-12);
}

TEST(ExportSkeleton, FileTransformsKeepEveryWorldPosition) {
  const rig::RigDefinition rig = test_clips::Vitruvian();
  const rig::Clip clip = test_clips::Motion(rig, 30, 5);
  for (const BoneAxes axes : {BoneAxes::kBlender, BoneAxes::kWorld}) {
    const ExportSkeleton s = MakeExportSkeleton(clip.skeleton, BoneNames::kRig, nullptr, axes);
    for (const rig::Pose& pose : clip.poses) {
      // The naive reference: world transforms from the file's local ones, joint by joint.
      std::vector<Eigen::Isometry3d> world(static_cast<size_t>(s.size()));
      for (int j = 0; j < s.size(); ++j) {
        const ExportJoint& e = s.joints[static_cast<size_t>(j)];
        const Eigen::Quaterniond local = e.joint >= 0 ? pose.local_rotations[static_cast<size_t>(e.joint)] : Eigen::Quaterniond::Identity();
        const Eigen::Vector3d t = j == 0 ? pose.root_translation : e.offset;
        Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
        m.translate(s.FileTranslation(j, t));
        m.rotate(s.FileRotation(j, local));
        world[static_cast<size_t>(j)] = e.parent < 0 ? m : world[static_cast<size_t>(e.parent)] * m;
      }
      const auto want = test_clips::ExportedPositions(s, clip, pose);
      for (int j = 0; j < s.size(); ++j) {
        ASSERT_LT((world[static_cast<size_t>(j)].translation() - want[static_cast<size_t>(j)].second).norm(), 1e-12) << want[static_cast<size_t>(j)].first;
        // The joint's world frame is its bone frame turned by the clip's world rotation.
        if (s.joints[static_cast<size_t>(j)].joint < 0) continue;
        std::vector<Eigen::Isometry3d> fk(clip.skeleton.joints.size());
        rig::ComputeWorldTransforms(clip.skeleton, pose, fk);
        const Eigen::Quaterniond expected(fk[static_cast<size_t>(j)].rotation() * s.joints[static_cast<size_t>(j)].frame.toRotationMatrix());
        ASSERT_LT(AngleDeg(Eigen::Quaterniond(world[static_cast<size_t>(j)].rotation()), expected), 1e-9);
      }
    }
  }
}

TEST(ExportSkeleton, EndSitesBecomeLeafJointsNamedAfterTheirJoint) {
  auto bvh = rig::ReadBvh(test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh");
  ASSERT_TRUE(bvh.ok());
  const rig::Skeleton& k = bvh->clip.skeleton;
  const ExportSkeleton s = MakeExportSkeleton(k, BoneNames::kRig, nullptr);
  int ends = 0;
  for (const ExportJoint& e : s.joints) {
    if (e.joint >= 0) continue;
    ++ends;
    EXPECT_EQ(e.name, k.joints[static_cast<size_t>(e.parent)].name + "_End");
    EXPECT_TRUE(s.children[static_cast<size_t>(&e - s.joints.data())].empty());
  }
  int sites = 0;
  for (const rig::Joint& j : k.joints) sites += j.end_site ? 1 : 0;
  EXPECT_EQ(ends, sites);
  EXPECT_GT(ends, 3);
  // A zero End Site (how a BVH leaf JOINT closes) is no joint of its own.
  rig::Skeleton zero = k;
  for (rig::Joint& j : zero.joints) {
    if (j.end_site) j.end_site = Eigen::Vector3d::Zero();
  }
  EXPECT_EQ(MakeExportSkeleton(zero, BoneNames::kRig, nullptr).size(), zero.num_joints());
}

}  // namespace
}  // namespace geomocap::exporters
