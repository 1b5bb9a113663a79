// The 2D body model (thesis 4.2.2) end to end on rendered sequences: joints against the truth's
// 2D joints with the true extremities and with the tracker's, thresholds at the measured
// figures (docs/ACCURACY.md) plus margin, no limb outside its planar ranges, and the CSV rows.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "geomocap/pipeline/pose2d.h"
#include "geomocap/synth/sequence.h"
#include "support/test_paths.h"

namespace geomocap::pipeline {
namespace {

Pose2dOptions Options() {
  Pose2dOptions o;
  const auto rigs = test::SourceDir() / "rigs";
  auto body = LoadPlanarBody(rigs / "vitruvian.json", rigs / "maps" / "vitruvian.json", rigs / "limits" / "planar_2d.json");
  EXPECT_TRUE(body.ok()) << body.status().message();
  if (body.ok()) o.body = *body;
  auto profile = FindProfile("biped_standing", rigs / "profiles");
  EXPECT_TRUE(profile.ok());
  if (profile.ok()) o.track.tracker.profile = *profile;
  return o;
}

TEST(Pose2dAccuracy, WaveAndJumpingJacksFrontViews) {
  const auto dir = test::MakeTempDir("pose2d_accuracy");
  const auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
  ASSERT_TRUE(map.ok());
  struct Case {
    const char* motion;
    double max_elbow_pct, max_knee_pct;  // median, % of height, true extremities as input
  };
  for (const Case& c : {Case{"wave", 7.5, 2.0}, Case{"jumping_jacks", 10.5, 4.0}}) {
    synth::SequenceOptions so;
    so.motion = c.motion;
    so.camera.image_size = cv::Size(320, 240);
    so.max_frames = 60;
    ASSERT_TRUE(synth::RenderSequence(so, dir / c.motion).ok()) << c.motion;
    for (Pose2dInput input : {Pose2dInput::kTruthTips, Pose2dInput::kTracked}) {
      auto r = EvaluatePose2d(dir / c.motion / "front", Options(), input, *map);
      ASSERT_TRUE(r.ok()) << r.status().message();
      ASSERT_EQ(r->rows.size(), 4u);
      std::printf("%-14s %-7s elbows %.2f %%, knees %.2f %%, tips %.2f %% of %.0f px\n", c.motion,
                  input == Pose2dInput::kTruthTips ? "truth" : "tracked", r->rows[1].median_pct, r->rows[2].median_pct,
                  r->rows[3].median_pct, r->height_px);
      EXPECT_EQ(r->frames, 60);
      EXPECT_EQ(r->limit_violations, 0);
      const double slack = input == Pose2dInput::kTruthTips ? 1.0 : 1.5;  // the tracker's points cost a little
      EXPECT_LE(r->rows[1].median_pct, c.max_elbow_pct * slack) << c.motion;
      EXPECT_LE(r->rows[2].median_pct, c.max_knee_pct * slack) << c.motion;
      if (input == Pose2dInput::kTruthTips) {
        EXPECT_LE(r->rows[3].median_pct, 0.5) << "the true tips are reached";
      }
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Pose2dAccuracy, CsvRowsAndMissingTruth) {
  ik::PlanarBodyPose pose;
  pose.limbs[0].held = true;
  std::string csv;
  AppendPose2dRows(3, pose, &csv);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 15);
  EXPECT_NE(csv.find("3,left_elbow,0.00,0.00,1\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("3,right_knee,0.00,0.00,0\n"), std::string::npos) << csv;
  const auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
  ASSERT_TRUE(map.ok());
  auto r = EvaluatePose2d("/nonexistent/view", Options(), Pose2dInput::kTracked, *map);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("/nonexistent/view"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::pipeline
