#include "geomocap/rig/kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "geomocap/rig/bvh_reader.h"
#include "rig/rig_test_util.h"

namespace geomocap::rig {
namespace {

using test::AngleBetween;
using test::kExactTolerance;

constexpr double kPi = std::numbers::pi;

Eigen::Quaterniond AboutZ(double deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitZ()));
}
Eigen::Quaterniond AboutX(double deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitX()));
}

// Root -> A (offset +X 2) -> B (offset +X 3, End Site +X 1).
Skeleton Arm() {
  Skeleton s;
  s.joints.resize(3);
  s.joints[0].name = "Root";
  s.joints[1].name = "A";
  s.joints[1].parent = 0;
  s.joints[1].rest_offset = {2, 0, 0};
  s.joints[2].name = "B";
  s.joints[2].parent = 1;
  s.joints[2].rest_offset = {3, 0, 0};
  s.joints[2].end_site = Eigen::Vector3d(1, 0, 0);
  return s;
}

TEST(ForwardKinematics, ChainWithNinetyDegreeBendsMatchesHandComputation) {
  const Skeleton s = Arm();
  Pose p = RestPose(s);
  p.root_translation = {10, 0, 0};
  p.local_rotations[0] = AboutZ(90);  // the arm now points along +Y
  p.local_rotations[1] = AboutZ(90);  // and bends back toward -X at A
  const auto world = test::WorldTransforms(s, p);
  // Root (10,0,0); A = root + Rz90 (2,0,0) = (10,2,0); B = A + Rz180 (3,0,0) = (7,2,0);
  // End Site = B + Rz180 (1,0,0) = (6,2,0).
  EXPECT_LT((world[0].translation() - Eigen::Vector3d(10, 0, 0)).norm(), kExactTolerance);
  EXPECT_LT((world[1].translation() - Eigen::Vector3d(10, 2, 0)).norm(), kExactTolerance);
  EXPECT_LT((world[2].translation() - Eigen::Vector3d(7, 2, 0)).norm(), kExactTolerance);
  EXPECT_LT((world[2] * *s.joints[2].end_site - Eigen::Vector3d(6, 2, 0)).norm(), kExactTolerance);
  EXPECT_LT(AngleBetween(Eigen::Quaterniond(world[2].rotation()), AboutZ(180)), kExactTolerance);
}

TEST(ForwardKinematics, PerJointTranslationsReplaceRestOffsets) {
  const Skeleton s = Arm();
  Pose p = RestPose(s);
  p.local_translations = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 4, 0), Eigen::Vector3d(0, 0, 1)};
  p.root_translation = {0, 0, 1};  // read instead of local_translations[0]
  const auto world = test::WorldTransforms(s, p);
  EXPECT_LT((world[0].translation() - Eigen::Vector3d(0, 0, 1)).norm(), kExactTolerance);
  EXPECT_LT((world[1].translation() - Eigen::Vector3d(0, 4, 1)).norm(), kExactTolerance);
  EXPECT_LT((world[2].translation() - Eigen::Vector3d(0, 4, 2)).norm(), kExactTolerance);
}

TEST(ForwardKinematics, RefusesMismatchedSizesWithoutWriting) {
  const Skeleton s = Arm();
  Pose p = RestPose(s);
  std::vector<Eigen::Isometry3d> world(2, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(ComputeWorldTransforms(s, p, world));
  world.resize(3, Eigen::Isometry3d::Identity());
  world[1].translation() = Eigen::Vector3d(42, 0, 0);
  p.local_rotations.pop_back();
  EXPECT_FALSE(ComputeWorldTransforms(s, p, world));
  p = RestPose(s);
  p.local_translations.resize(2);
  EXPECT_FALSE(ComputeWorldTransforms(s, p, world));
  EXPECT_EQ(world[1].translation().x(), 42);
}

// Naive reference: a joint's world position by walking up its chain, p <- R_k p + t_k.
Eigen::Vector3d NaiveWorldPosition(const Skeleton& s, const Pose& pose, int joint) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int k = joint; k >= 0; k = s.joints[static_cast<size_t>(k)].parent) {
    const size_t i = static_cast<size_t>(k);
    const Eigen::Vector3d t = k == 0                            ? pose.root_translation
                              : pose.local_translations.empty() ? s.joints[i].rest_offset
                                                                : pose.local_translations[i];
    p = pose.local_rotations[i].toRotationMatrix() * p + t;
  }
  return p;
}

TEST(ForwardKinematics, MatchesNaiveReferenceOnRealCmuRigWithRandomPoses) {
  const auto clip = ReadBvh(test::FixturePath("cmu_131_01_first6.bvh"));
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Skeleton& s = clip->clip.skeleton;
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  for (int trial = 0; trial < 20; ++trial) {
    Pose p = RestPose(s);
    p.root_translation = {normal(rng), normal(rng), normal(rng)};
    for (auto& q : p.local_rotations)
      q = Eigen::Quaterniond(Eigen::Vector4d(normal(rng), normal(rng), normal(rng), normal(rng))).normalized();
    ASSERT_TRUE(ComputeWorldTransforms(s, p, world));
    for (int j = 0; j < s.num_joints(); ++j) {
      EXPECT_LT((world[static_cast<size_t>(j)].translation() - NaiveWorldPosition(s, p, j)).norm(), 1e-9) << j;
    }
  }
}

// Two frames one second apart: root moves (0,0,0) -> (2,4,6), joint A turns 0 -> 90 deg about Z.
Clip TwoFrames() {
  Clip clip;
  clip.skeleton = Arm();
  clip.frame_time_s = 1.0;
  clip.poses.assign(2, RestPose(clip.skeleton));
  clip.poses[1].root_translation = {2, 4, 6};
  clip.poses[1].local_rotations[1] = AboutZ(90);
  clip.poses[1].local_rotations[2] = AboutX(60);
  return clip;
}

TEST(SampleClip, InterpolatesBetweenFrames) {
  const Clip clip = TwoFrames();
  Pose out;
  ASSERT_TRUE(SampleClip(clip, 0.25, &out));
  EXPECT_LT((out.root_translation - Eigen::Vector3d(0.5, 1, 1.5)).norm(), kExactTolerance);
  EXPECT_LT(AngleBetween(out.local_rotations[1], AboutZ(22.5)), kExactTolerance);
  EXPECT_LT(AngleBetween(out.local_rotations[2], AboutX(15)), kExactTolerance);
  EXPECT_LT(AngleBetween(out.local_rotations[0], Eigen::Quaterniond::Identity()), kExactTolerance);
  EXPECT_TRUE(out.local_translations.empty());
  EXPECT_TRUE(ValidatePose(clip.skeleton, out).ok());
}

TEST(SampleClip, ClampsAtTheEndsAndHitsFramesExactly) {
  Clip clip = TwoFrames();
  clip.frame_time_s = 0.1;
  clip.poses.push_back(clip.poses[0]);
  Pose out;
  ASSERT_TRUE(SampleClip(clip, -5.0, &out));
  EXPECT_EQ(out.root_translation, clip.poses[0].root_translation);
  ASSERT_TRUE(SampleClip(clip, 99.0, &out));
  EXPECT_EQ(out.root_translation, clip.poses[2].root_translation);
  ASSERT_TRUE(SampleClip(clip, std::numeric_limits<double>::infinity(), &out));
  EXPECT_EQ(out.root_translation, clip.poses[2].root_translation);
  ASSERT_TRUE(SampleClip(clip, 0.1, &out));  // 0.1 / 0.1 is not exactly 1 in binary
  EXPECT_EQ(out.root_translation, clip.poses[1].root_translation);
  EXPECT_LT(AngleBetween(out.local_rotations[1], AboutZ(90)), kExactTolerance);
}

TEST(SampleClip, IsSignAgnosticAndTakesTheShortestArc) {
  Clip clip = TwoFrames();
  Pose reference;
  ASSERT_TRUE(SampleClip(clip, 0.5, &reference));
  // The same rotations with their signs flipped give the same samples.
  clip.poses[1].local_rotations[1].coeffs() *= -1.0;
  clip.poses[0].local_rotations[2].coeffs() *= -1.0;
  Pose flipped;
  ASSERT_TRUE(SampleClip(clip, 0.5, &flipped));
  for (size_t j = 0; j < reference.local_rotations.size(); ++j) {
    EXPECT_LT(AngleBetween(reference.local_rotations[j], flipped.local_rotations[j]), kExactTolerance) << j;
  }
  // 170 deg -> -170 deg about Z: the short way passes through 180, not through 0.
  clip.poses[0].local_rotations[1] = AboutZ(170);
  clip.poses[1].local_rotations[1] = AboutZ(-170);
  Pose out;
  ASSERT_TRUE(SampleClip(clip, 0.5, &out));
  EXPECT_LT(AngleBetween(out.local_rotations[1], AboutZ(180)), 1e-9);
  ASSERT_TRUE(SampleClip(clip, 0.25, &out));
  EXPECT_LT(AngleBetween(out.local_rotations[1], AboutZ(175)), 1e-9);
}

TEST(SampleClip, LerpsPerJointTranslations) {
  Clip clip = TwoFrames();
  clip.poses[1].local_translations = {Eigen::Vector3d(2, 4, 6), Eigen::Vector3d(2, 2, 0), Eigen::Vector3d(3, 0, 4)};
  Pose out;
  ASSERT_TRUE(SampleClip(clip, 0.5, &out));
  ASSERT_EQ(out.local_translations.size(), 3u);
  // Frame 0 has none: its rest offsets (2,0,0) and (3,0,0) stand in.
  EXPECT_LT((out.local_translations[1] - Eigen::Vector3d(2, 1, 0)).norm(), kExactTolerance);
  EXPECT_LT((out.local_translations[2] - Eigen::Vector3d(3, 0, 2)).norm(), kExactTolerance);
  EXPECT_LT((out.local_translations[0] - out.root_translation).norm(), kExactTolerance);
}

TEST(SampleClip, RefusesBadInputWithoutTouchingOutput) {
  Clip clip = TwoFrames();
  Pose out = RestPose(clip.skeleton);
  out.root_translation = {7, 7, 7};
  EXPECT_FALSE(SampleClip(clip, std::numeric_limits<double>::quiet_NaN(), &out));
  EXPECT_FALSE(SampleClip(clip, 0.5, nullptr));
  clip.poses[1].local_rotations.pop_back();
  EXPECT_FALSE(SampleClip(clip, 0.5, &out));
  clip.poses.clear();
  EXPECT_FALSE(SampleClip(clip, 0.0, &out));
  EXPECT_EQ(out.root_translation, Eigen::Vector3d(7, 7, 7));
}

TEST(HotLoop, SamplingAndForwardKinematicsAllocateNothingAfterWarmUp) {
  auto bvh = ReadBvh(test::FixturePath("six_channels.bvh"));
  ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
  const Clip& clip = bvh->clip;
  Pose pose;
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  ASSERT_TRUE(SampleClip(clip, 0.0, &pose));  // warm-up sizes `pose`
  const long before = test::AllocationCount();
  bool ok = true;
  for (int k = 0; k < 100; ++k) {
    ok = SampleClip(clip, 0.001 * k, &pose) && ok;
    ok = ComputeWorldTransforms(clip.skeleton, pose, world) && ok;
  }
  const long after = test::AllocationCount();
  EXPECT_TRUE(ok);
  EXPECT_EQ(after - before, 0);
  // The counter works: an allocation that escapes is counted.
  static std::vector<int>* volatile sink = nullptr;
  sink = new std::vector<int>(10);
  EXPECT_GT(test::AllocationCount(), after);
  delete sink;
}

}  // namespace
}  // namespace geomocap::rig
