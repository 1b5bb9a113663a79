// Two-view 3D points (thesis 4.1) end to end on a rendered sequence with both views: every
// extremity found in 3D, errors against the truth's 3D joints at the measured figures
// (docs/ACCURACY.md) plus margin, and views of different lengths refused.
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomocap/eval/ground_truth.h"
#include "geomocap/evaluation/track3d_eval.h"
#include "geomocap/pipeline/track3d.h"
#include "geomocap/synth/sequence.h"
#include "support/test_paths.h"

namespace geomocap::pipeline {
namespace {

TEST(Track3dAccuracy, JumpingJacksFromTwoViews) {
  const auto dir = test::MakeTempDir("track3d_accuracy");
  synth::SequenceOptions so;
  so.motion = "jumping_jacks";
  so.views = synth::ViewSet::kBoth;
  so.camera.image_size = cv::Size(320, 240);
  so.max_frames = 60;
  ASSERT_TRUE(synth::RenderSequence(so, dir / "jj").ok());
  auto profile = FindProfile("biped_standing", test::SourceDir() / "rigs" / "profiles");
  ASSERT_TRUE(profile.ok());
  Track3dOptions o;
  o.front.tracker.profile = *profile;
  o.side.tracker.profile = *profile;
  auto r = EvaluateTrack3d(dir / "jj" / "front", dir / "jj" / "side", o, 1.75);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->frames, 60);
  ASSERT_EQ(r->rows.size(), 5u);
  for (const Track3dLabelError& row : r->rows) {
    std::printf("%-11s median %.1f cm, 90th percentile %.1f cm over %ld frames\n", row.label.c_str(), row.median_cm, row.p90_cm, row.samples);
    EXPECT_GE(row.samples, 55) << row.label;
    EXPECT_LT(row.median_cm, 13.0) << row.label;  // measured 5-10 cm on the 120-frame benchmark
  }
  EXPECT_GT(r->both, 100);
  // Normalised by the head point's height, the head sits at height 1 whenever it is seen, arms
  // raised or not (by each frame's silhouette height it sinks below 1 when the hands go up).
  double lowest_by[2] = {2, 2};
  for (const auto scale : {Track3dOptions::Scale::kHead, Track3dOptions::Scale::kSilhouette}) {
    Track3dOptions scaled = o;
    scaled.scale = scale;
    Track3dRunner runner(scaled);
    ASSERT_TRUE(runner.Validate().ok());
    double lowest = 2;
    fusion::TrackedFrame3d points;
    for (int i = 0; i < 60; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "mask_%05d.png", i);
      const cv::Mat f = cv::imread((dir / "jj" / "front" / "masks" / name).string(), cv::IMREAD_GRAYSCALE);
      const cv::Mat s = cv::imread((dir / "jj" / "side" / "masks" / name).string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(f.empty() || s.empty()) << name;
      ASSERT_TRUE(runner.Run(f, s, i, &points).ok());
      if (points.points[0] && points.points[0]->source == fusion::Source::kBothViews) lowest = std::min(lowest, points.points[0]->position.y());
    }
    lowest_by[scale == Track3dOptions::Scale::kHead ? 0 : 1] = lowest;
  }
  std::printf("lowest head height: %.3f by the head, %.3f by the silhouette\n", lowest_by[0], lowest_by[1]);
  EXPECT_GT(lowest_by[0], 0.995);
  EXPECT_LT(lowest_by[1], lowest_by[0] - 0.005);
  // Root motion: both silhouettes shifted one pixel per frame to their image's right (the
  // side camera's right is -Z) travel +X and -Z by a pixel over the views' heights per frame.
  {
    Track3dRunner runner(o);
    fusion::TrackedFrame3d points;
    double hf = 0;
    for (int i = 0; i < 30; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "mask_%05d.png", i);
      cv::Mat f = cv::imread((dir / "jj" / "front" / "masks" / name).string(), cv::IMREAD_GRAYSCALE);
      cv::Mat s = cv::imread((dir / "jj" / "side" / "masks" / name).string(), cv::IMREAD_GRAYSCALE);
      const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, i, 0, 1, 0);
      cv::warpAffine(f, f, shift, f.size(), cv::INTER_NEAREST);
      cv::warpAffine(s, s, shift, s.size(), cv::INTER_NEAREST);
      ASSERT_TRUE(runner.Run(f, s, i, &points).ok());
      if (i == 0) {
        EXPECT_EQ(points.travel, Eigen::Vector3d::Zero());
        hf = runner.front().observation().measures.height;
      }
    }
    // 29 px at a height of hf px (the head scale is within a pixel or two of it).
    EXPECT_NEAR(points.travel.x(), 29.0 / hf, 0.02);
    EXPECT_LT(points.travel.z(), -0.05);
    // Jumping jacks hop: the rise is the true toes' lowest point's, within 2 % of the height.
    auto truth = eval::ReadTruthJson(dir / "jj" / "front");
    ASSERT_TRUE(truth.ok());
    auto sole = [&](size_t f) {
      const auto& roles = truth->frames[f].roles_3d;
      return std::min(roles[static_cast<size_t>(rig::BoneRole::kLeftToe)][1], roles[static_cast<size_t>(rig::BoneRole::kRightToe)][1]);
    };
    EXPECT_NEAR(points.travel.y(), std::max(0.0, (sole(29) - sole(0)) / 1.75), 0.02);
  }
  Track3dOptions::Scale parsed;
  EXPECT_TRUE(ParseViewScale("standing", &parsed));
  EXPECT_EQ(parsed, Track3dOptions::Scale::kStanding);
  EXPECT_FALSE(ParseViewScale("Head", &parsed));
  // Views of different lengths are refused, naming both counts.
  std::filesystem::remove(dir / "jj" / "side" / "masks" / "mask_00059.png");
  auto bad = EvaluateTrack3d(dir / "jj" / "front", dir / "jj" / "side", o, 1.75);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("60 and 59"), std::string::npos) << bad.status().message();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::pipeline
