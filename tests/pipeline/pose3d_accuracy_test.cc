// The vitruvian rig posed in 3D (pipeline/pose3d.h) on a rendered two-view sequence of the same
// rig: from the true extremities the joints come back within centimetres and the proportions
// near 1; from our tracked points within the measured figures (docs/ACCURACY.md) plus margin;
// no frame outside the limits; one camera runs on the front view alone; bad options named.
#include <cstdio>

#include <gtest/gtest.h>

#include "geomocap/pipeline/pose3d.h"
#include "geomocap/synth/sequence.h"
#include "support/test_paths.h"

namespace geomocap::pipeline {
namespace {

class Pose3dAccuracy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(test::MakeTempDir("pose3d_accuracy"));
    synth::SequenceOptions so;
    so.motion = "jumping_jacks";
    so.views = synth::ViewSet::kBoth;
    so.camera.image_size = cv::Size(320, 240);
    so.max_frames = 60;
    ASSERT_TRUE(synth::RenderSequence(so, *dir_ / "jj").ok());
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static Pose3dEvalOptions Options(Pose3dInput input) {
    Pose3dEvalOptions o;
    auto profile = FindProfile("biped_standing", test::SourceDir() / "rigs" / "profiles");
    EXPECT_TRUE(profile.ok());
    o.track.front.tracker.profile = *profile;
    o.track.side.tracker.profile = *profile;
    o.input = input;
    return o;
  }
  static rig::RigDefinition Rig() {
    auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
    EXPECT_TRUE(rig.ok());
    return *rig;
  }
  static rig::BoneMap Map() {
    auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
    EXPECT_TRUE(map.ok());
    return *map;
  }
  static void Print(const char* what, const Pose3dEvalResult& r) {
    std::printf("%s: proportions %.3f %.3f %.3f, %.2f ms/frame\n", what, r.proportions.arms, r.proportions.legs, r.proportions.trunk,
                r.solve_ms_median);
    for (const Pose3dEvalRow& row : r.rows) std::printf("  %-26s median %.1f %s, p90 %.1f\n", row.what.c_str(), row.median, row.unit.c_str(), row.p90);
  }
  static std::filesystem::path* dir_;
};
std::filesystem::path* Pose3dAccuracy::dir_ = nullptr;

TEST_F(Pose3dAccuracy, TrueExtremitiesFromTwoViews) {
  auto r = EvaluatePose3d(*dir_ / "jj" / "front", *dir_ / "jj" / "side", Rig(), Map(), Options(Pose3dInput::kTruthTips));
  ASSERT_TRUE(r.ok()) << r.status().message();
  Print("truth", *r);
  EXPECT_EQ(r->frames, 60);
  EXPECT_EQ(r->frames_outside_limits, 0);
  ASSERT_EQ(r->rows.size(), 6u);
  EXPECT_LT(r->rows[0].median, 1.5);  // the targets: measured 0.3 cm on the 120-frame benchmark
  EXPECT_LT(r->rows[1].median, 2.0);  // wrists and ankles: 0.5
  EXPECT_LT(r->rows[2].median, 1.5);  // elbows and knees: 1.0 (the pose recovered from its own extremities)
  EXPECT_LT(r->rows[4].median, 4.0);  // elbow flexion, degrees: 1.2
  EXPECT_LT(r->rows[5].median, 9.0);  // knee flexion: 5.4
  // The sequence is the rig itself: fitted, its proportions come back near 1.
  Pose3dEvalOptions fit = Options(Pose3dInput::kTruthTips);
  fit.pose.proportion_frames = 30;
  auto fitted = EvaluatePose3d(*dir_ / "jj" / "front", *dir_ / "jj" / "side", Rig(), Map(), fit);
  ASSERT_TRUE(fitted.ok()) << fitted.status().message();
  Print("truth, proportions fitted", *fitted);
  EXPECT_NEAR(fitted->proportions.arms, 1.0, 0.03);
  EXPECT_NEAR(fitted->proportions.legs, 1.0, 0.07);
  EXPECT_EQ(fitted->frames, 60);
  EXPECT_EQ(fitted->frames_outside_limits, 0);
}

TEST_F(Pose3dAccuracy, TrackedPointsFromTwoViewsAndOneCamera) {
  auto two = EvaluatePose3d(*dir_ / "jj" / "front", *dir_ / "jj" / "side", Rig(), Map(), Options(Pose3dInput::kTracked));
  ASSERT_TRUE(two.ok()) << two.status().message();
  Print("tracked", *two);
  EXPECT_EQ(two->frames_outside_limits, 0);
  EXPECT_LT(two->rows[0].median, 9.0);   // measured 5.4 cm
  EXPECT_LT(two->rows[2].median, 10.0);  // measured 7.0 cm
  auto one = EvaluatePose3d(*dir_ / "jj" / "front", "", Rig(), Map(), Options(Pose3dInput::kTracked));
  ASSERT_TRUE(one.ok()) << one.status().message();
  Print("one camera", *one);
  EXPECT_EQ(one->frames, 60);
  EXPECT_EQ(one->frames_outside_limits, 0);
  EXPECT_LT(one->rows[0].median, 20.0);  // a frontal motion: little depth to lose
}

TEST(Pose3dRunner, BadOptionsAndMapsAreNamed) {
  auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
  auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
  ASSERT_TRUE(rig.ok() && map.ok());
  Pose3dOptions o;
  o.height_m = 0;
  auto r = Pose3dRunner::Create(*rig, *map, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("height_m"), std::string::npos) << r.status().message();
  rig::BoneMap bad = *map;
  bad.roles[static_cast<size_t>(rig::BoneRole::kLeftElbow)] = {{"no_such_joint", false}};
  r = Pose3dRunner::Create(*rig, bad, Pose3dOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("left_elbow"), std::string::npos) << r.status().message();
  // A short clip (fewer frames than the proportion window) still comes out whole on Finish.
  Pose3dOptions fit;
  fit.proportion_frames = 30;
  auto runner = Pose3dRunner::Create(*rig, *map, fit);
  ASSERT_TRUE(runner.ok());
  fusion::TrackedFrame3d points;
  points.centre = Eigen::Vector3d(0, 0.55, 0);
  std::vector<PoseFrame> ready;
  for (int f = 0; f < 3; ++f) ASSERT_TRUE(runner->Push(f, points, &ready).ok());
  EXPECT_TRUE(ready.empty());
  ASSERT_TRUE(runner->Finish(&ready).ok());
  ASSERT_EQ(ready.size(), 3u);
  const rig::Clip clip = MakeClip(runner->skeleton(), ready, 1.0 / 30);
  EXPECT_EQ(clip.num_frames(), 3);
  EXPECT_TRUE(clip.Validate().ok()) << clip.Validate().message();
}

// The solver's cancel flag stops the image fit inside the frame too (Pose3dOptions::body_fit
// takes it when its own is empty): Ctrl-C in capture does not wait for a cold first frame.
TEST(Pose3dRunner, TheCancelFlagStopsTheImageFit) {
  auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
  auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
  ASSERT_TRUE(rig.ok() && map.ok());
  Pose3dOptions o;
  int polls = 0;
  o.solver.cancelled = [&] { return ++polls > 2; };
  auto runner = Pose3dRunner::Create(*rig, *map, o);
  ASSERT_TRUE(runner.ok());
  fusion::TrackedFrame3d points;
  points.centre = Eigen::Vector3d(0, 0.55, 0);
  std::vector<PoseFrame> ready;
  const Status s = runner->Push(0, points, &ready);
  EXPECT_EQ(s.code(), StatusCode::kCancelled) << s.message();
  EXPECT_EQ(polls, 3) << "polled between iterations, stopped at the first raised flag";
  EXPECT_TRUE(ready.empty());
}

}  // namespace
}  // namespace geomocap::pipeline
