// The reader and forward kinematics on real captures from ../shared (CMU, Bandai-Namco, the
// assimp and bvh-python test files, the verification samples). Skipped with a message when
// ../shared is absent; the CMU excerpt in tests/data/bvh always runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <numbers>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "rig/rig_test_util.h"
#include "support/test_paths.h"

namespace geomocap::rig {
namespace {

std::filesystem::path SharedRoot() { return ::geomocap::test::SharedDataDir().parent_path(); }

struct RealClip {
  const char* path;  // relative to ../shared
  int joints;
  int frames;
  double frame_time_s;
  size_t warnings;
  const char* hips;
  const char* left_foot;
  const char* right_foot;
  bool per_joint_translations;
};

// Names the clip in test listings (otherwise GoogleTest prints the struct's bytes).
void PrintTo(const RealClip& clip, std::ostream* os) { *os << clip.path; }

// Expected counts read off the files' headers (grep -c JOINT/ROOT, "Frames:", "Frame Time:").
const RealClip kClips[] = {
    {"data/mocap/cmu/cmu_01_01.bvh", 31, 2752, 0.0083333, 0, "Hips", "LeftFoot", "RightFoot", false},
    {"data/mocap/cmu/cmu_02_01.bvh", 31, 343, 0.008333, 0, "Hips", "LeftFoot", "RightFoot", false},
    {"data/mocap/cmu/cmu_05_06.bvh", 31, 885, 0.008333, 0, "Hips", "LeftFoot", "RightFoot", false},
    {"data/mocap/cmu/cmu_12_01_walk.bvh", 31, 524, 0.0083333, 0, "Hips", "LeftFoot", "RightFoot", false},
    {"data/mocap/cmu/cmu_131_01.bvh", 31, 994, 0.0083333, 0, "Hips", "LeftAnkle", "RightAnkle", false},
    {"data/mocap/cmu/cmu_131_03.bvh", 31, 1102, 0.0083333, 0, "Hips", "LeftAnkle", "RightAnkle", false},
    {"data/mocap/bandai-namco/dataset-1_dash_normal_001.bvh", 22, 20, 0.0333333, 0, "Hips", "Foot_L", "Foot_R", true},
    {"data/mocap/bandai-namco/dataset-1_walk_normal_001.bvh", 22, -1, 0.0333333, 0, "Hips", "Foot_L", "Foot_R", true},
    {"data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh", 22, -1, 0.0333333, 0, "Hips", "Foot_L", "Foot_R", true},
    {"data/mocap/edge-cases/Boxing_Toes.bvh", 21, 3069, 0.01, 1, "Hips", "LeftAnkle", "RightAnkle", false},
    {"data/mocap/edge-cases/mixamo_test_freebvh.bvh", 55, 69, 0.0333333, 0, "mixamorig:Hips", "mixamorig:LeftFoot",
     "mixamorig:RightFoot", false},
    {"data/mocap/edge-cases/test_mocapbank.bvh", 19, 455, 0.033333, 0, "Hips", "LeftAnkle", "RightAnkle", false},
    {"verification-samples/bvh/cmu_01_01.bvh", 31, 2752, 0.0083333, 0, "Hips", "LeftFoot", "RightFoot", false},
    {"verification-samples/bvh/cmu_12_01_walk.bvh", 31, 524, 0.0083333, 0, "Hips", "LeftFoot", "RightFoot", false},
    {"verification-samples/bvh/Boxing_Toes.bvh", 21, 3069, 0.01, 1, "Hips", "LeftAnkle", "RightAnkle", false},
    {"verification-samples/bvh/pybvh_test2_yxz.bvh", 23, 61, 0.008333, 0, "Hips", "LeftAnkle", "RightAnkle", false},
};

class RealBvh : public ::testing::TestWithParam<RealClip> {};

// Distance of each joint from its parent, in every frame, must stay what it was in frame 0 (the
// rig is rigid) except where the file animates that joint's translation on purpose.
TEST_P(RealBvh, CountsTimingAndForwardKinematicsSanity) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const RealClip& c = GetParam();
  const auto start = std::chrono::steady_clock::now();
  const auto r = ReadBvh(SharedRoot() / c.path);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::printf("  %s: %d joints, %d frames, read in %.1f ms\n", c.path, r->clip.skeleton.num_joints(),
              r->clip.num_frames(), ms);
  const Clip& clip = r->clip;
  EXPECT_TRUE(clip.Validate().ok()) << clip.Validate().ToString();
  EXPECT_EQ(clip.skeleton.num_joints(), c.joints);
  if (c.frames >= 0) {
    EXPECT_EQ(clip.num_frames(), c.frames);
  }
  EXPECT_GT(clip.num_frames(), 1);
  EXPECT_NEAR(clip.frame_time_s, c.frame_time_s, 1e-12);
  EXPECT_EQ(r->warnings.size(), c.warnings);
  for (const std::string& w : r->warnings) std::printf("  warning: %s\n", w.c_str());
  EXPECT_EQ(!clip.poses.front().local_translations.empty(), c.per_joint_translations);

  const int hips = clip.skeleton.FindJoint(c.hips);
  const int lfoot = clip.skeleton.FindJoint(c.left_foot);
  const int rfoot = clip.skeleton.FindJoint(c.right_foot);
  ASSERT_GE(hips, 0);
  ASSERT_GE(lfoot, 0);
  ASSERT_GE(rfoot, 0);

  const size_t n = clip.skeleton.joints.size();
  std::vector<Eigen::Isometry3d> world(n);
  std::vector<double> length0(n, 0.0);
  std::vector<double> worst(n, 0.0);
  for (int f = 0; f < clip.num_frames(); ++f) {
    ASSERT_TRUE(ComputeWorldTransforms(clip.skeleton, clip.poses[static_cast<size_t>(f)], world));
    if (f == 0) {
      // Y up, standing: both feet below the hips.
      EXPECT_LT(world[static_cast<size_t>(lfoot)].translation().y(),
                world[static_cast<size_t>(hips)].translation().y());
      EXPECT_LT(world[static_cast<size_t>(rfoot)].translation().y(),
                world[static_cast<size_t>(hips)].translation().y());
    }
    for (size_t j = 1; j < n; ++j) {
      const double len =
          (world[j].translation() - world[static_cast<size_t>(clip.skeleton.joints[j].parent)].translation()).norm();
      if (f == 0) length0[j] = len;
      worst[j] = std::max(worst[j], std::abs(len - length0[j]));
    }
  }
  for (size_t j = 1; j < n; ++j) {
    const Joint& joint = clip.skeleton.joints[j];
    if (c.per_joint_translations && joint.parent == 0) continue;  // the animated root motion
    // Rigid bones: rounding only, or the printed precision where 6 channels repeat the OFFSET.
    const double tolerance = c.per_joint_translations ? test::kPrintedTolerance : 1e-9 * (1 + length0[j]);
    EXPECT_LE(worst[j], tolerance) << joint.name;
    if (!c.per_joint_translations) {
      EXPECT_NEAR(length0[j], joint.rest_offset.norm(), 1e-9 * (1 + length0[j])) << joint.name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, RealBvh, ::testing::ValuesIn(kClips),
                         [](const ::testing::TestParamInfo<RealClip>& clip_info) {
                           std::string name = std::filesystem::path(clip_info.param.path).stem().string() + "_" +
                                              std::to_string(clip_info.index);
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

TEST(RealBvhDetails, Cmu0101Is31JointsZyxAt120Hz) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto r = ReadBvh(SharedRoot() / "data/mocap/cmu/cmu_01_01.bvh");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NEAR(r->clip.frame_rate_hz(), 120.0, 0.01);
  for (const Joint& j : r->clip.skeleton.joints) EXPECT_EQ(j.rotation_order, RotationOrder::kZYX) << j.name;
  EXPECT_EQ(r->channels[0].size(), 6u);
  for (size_t j = 1; j < r->channels.size(); ++j) EXPECT_EQ(r->channels[j].size(), 3u);
}

TEST(RealBvhDetails, Cmu13101MixesRotationOrders) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto r = ReadBvh(SharedRoot() / "data/mocap/cmu/cmu_131_01.bvh");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Skeleton& s = r->clip.skeleton;
  int zxy = 0;
  for (const Joint& j : s.joints) zxy += j.rotation_order == RotationOrder::kZXY ? 1 : 0;
  EXPECT_EQ(zxy, 12);  // the arms, from the shoulders down
  EXPECT_EQ(s.joints[static_cast<size_t>(s.FindJoint("LeftElbow"))].rotation_order, RotationOrder::kZXY);
  EXPECT_EQ(s.joints[static_cast<size_t>(s.FindJoint("LeftKnee"))].rotation_order, RotationOrder::kZYX);
  EXPECT_EQ(s.joints[0].rotation_order, RotationOrder::kZYX);
}

TEST(RealBvhDetails, Cmu13101ExcerptInTheRepositoryHasMixedOrders) {
  const auto excerpt = ReadBvh(test::FixturePath("cmu_131_01_first6.bvh"));
  ASSERT_TRUE(excerpt.ok()) << excerpt.status().ToString();
  EXPECT_EQ(excerpt->clip.skeleton.num_joints(), 31);
  EXPECT_EQ(excerpt->clip.num_frames(), 6);
  int zxy = 0;
  for (const Joint& j : excerpt->clip.skeleton.joints) zxy += j.rotation_order == RotationOrder::kZXY ? 1 : 0;
  EXPECT_EQ(zxy, 12);
  EXPECT_TRUE(excerpt->clip.Validate().ok());
}

TEST(RealBvhDetails, Cmu13101ExcerptMatchesTheFullClip) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto excerpt = ReadBvh(test::FixturePath("cmu_131_01_first6.bvh"));
  ASSERT_TRUE(excerpt.ok()) << excerpt.status().ToString();
  const auto full = ReadBvh(SharedRoot() / "data/mocap/cmu/cmu_131_01.bvh");
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  for (size_t f = 0; f < 6; ++f) {
    EXPECT_EQ(excerpt->clip.poses[f].root_translation, full->clip.poses[f].root_translation);
    for (size_t j = 0; j < 31; ++j) {
      EXPECT_EQ(excerpt->clip.poses[f].local_rotations[j].coeffs(), full->clip.poses[f].local_rotations[j].coeffs());
    }
  }
}

TEST(RealBvhDetails, EveryBandaiNamcoClipHasSixChannelsOnEveryJoint) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SharedRoot() / "data/mocap/bandai-namco")) {
    if (entry.path().extension() != ".bvh") continue;
    ++files;
    SCOPED_TRACE(entry.path().filename().string());
    const auto r = ReadBvh(entry.path());
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->clip.skeleton.joints[0].name, "joint_Root");
    EXPECT_NEAR(r->clip.frame_rate_hz(), 30.0, 0.001);
    EXPECT_TRUE(r->warnings.empty());
    for (const auto& channels : r->channels) EXPECT_EQ(channels.size(), 6u);
    // The translation channels of rigid joints repeat the OFFSET (to the printed precision).
    const Pose& p = r->clip.poses.front();
    ASSERT_EQ(p.local_translations.size(), r->clip.skeleton.joints.size());
    const int spine = r->clip.skeleton.FindJoint("Spine");
    ASSERT_GE(spine, 0);
    EXPECT_LT((p.local_translations[static_cast<size_t>(spine)] -
               r->clip.skeleton.joints[static_cast<size_t>(spine)].rest_offset)
                  .norm(),
              test::kPrintedTolerance);
  }
  EXPECT_EQ(files, 15);
}

TEST(RealBvhDetails, BoxingToesReadsTheDeclaredFramesAndWarnsAboutTheExtraLine) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto r = ReadBvh(SharedRoot() / "data/mocap/edge-cases/Boxing_Toes.bvh");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->clip.num_frames(), 3069);
  ASSERT_EQ(r->warnings.size(), 1u);
  // Frame lines start at line 130; the 3070th is line 3199, the last of the file.
  EXPECT_NE(r->warnings[0].find("Boxing_Toes.bvh:3199: 1 frame line(s) beyond the 3069 declared"), std::string::npos)
      << r->warnings[0];
}

TEST(RealBvhDetails, VerificationSampleRotationChannelsBeforePositions) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto r = ReadBvh(SharedRoot() / "verification-samples/bvh/rotation_first_root.bvh");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Clip& clip = r->clip;
  ASSERT_EQ(clip.skeleton.num_joints(), 4);
  ASSERT_EQ(clip.num_frames(), 4);
  EXPECT_NEAR(clip.frame_time_s, 0.04, 1e-12);
  // Root: "Zrotation Xrotation Yrotation Xposition Yposition Zposition" = 5 -3 0 10 50 -20.
  EXPECT_EQ(clip.poses[0].root_translation, Eigen::Vector3d(10, 50, -20));
  EXPECT_EQ(clip.poses[3].root_translation, Eigen::Vector3d(13, 53, -17));
  constexpr double kDeg = std::numbers::pi / 180;
  EXPECT_LT(test::AngleBetween(clip.poses[0].local_rotations[0],
                               EulerToQuaternion(Eigen::Vector3d(-3, 0, 5) * kDeg, RotationOrder::kZXY)),
            test::kExactTolerance);
  EXPECT_EQ(clip.skeleton.joints[2].rotation_order, RotationOrder::kZYX);  // Head: Z Y X
  EXPECT_EQ(clip.skeleton.joints[3].rotation_order, RotationOrder::kXYZ);  // LeftLeg: X Y Z
  // Head values in frame 0 are Z=4 Y=5 X=6, so its rotation is Rz(4) Ry(5) Rx(6).
  EXPECT_LT(test::AngleBetween(clip.poses[0].local_rotations[2],
                               EulerToQuaternion(Eigen::Vector3d(6, 5, 4) * kDeg, RotationOrder::kZYX)),
            test::kExactTolerance);
  // Sampling halfway between frames 0 and 1 lerps the root: (10.5, 50.5, -19.5).
  Pose p;
  ASSERT_TRUE(SampleClip(clip, 0.02, &p));
  EXPECT_LT((p.root_translation - Eigen::Vector3d(10.5, 50.5, -19.5)).norm(), test::kExactTolerance);
  // End Sites: Head top 4 above the Head, LeftLeg foot 6 below.
  ASSERT_TRUE(clip.skeleton.joints[2].end_site.has_value());
  EXPECT_EQ(*clip.skeleton.joints[2].end_site, Eigen::Vector3d(0, 4, 0));
  EXPECT_FALSE(clip.skeleton.joints[1].end_site.has_value());
}

TEST(RealBvhDetails, LargeClipReadsFast) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto start = std::chrono::steady_clock::now();
  const auto r = ReadBvh(SharedRoot() / "data/mocap/bandai-namco/dataset-1_dance-short_normal_001.bvh");
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::printf("  2.4 MB Bandai-Namco dance: %d frames in %.1f ms\n", r->clip.num_frames(), ms);
  // Generous enough for a sanitizer build on a loaded machine; a stream-based parser of the
  // same file takes several times longer.
  EXPECT_LT(ms, 3000.0);
}

}  // namespace
}  // namespace geomocap::rig
