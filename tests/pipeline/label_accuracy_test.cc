// Intra-image labelling end to end (thesis 2.4): constructed figures whose labels are known, and
// error-rate thresholds on rendered clean sequences (docs/ACCURACY.md has the full table).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomocap/evaluation/intra_eval.h"
#include "geomocap/pipeline/intra_labeller.h"
#include "geomocap/synth/sequence.h"
#include "geomocap/synth/stick_figure.h"
#include "support/test_paths.h"

namespace geomocap::pipeline {
namespace {

using label::Extremity;

cv::Mat Figure(const char* name, synth::StickFigureTips* tips) {
  synth::StickFigurePose pose;
  EXPECT_TRUE(synth::NamedStickFigurePose(name, &pose));
  synth::StickFigureGeometry g;
  g.height_px = 200;
  g.pelvis = {160, 125};
  cv::Mat m = cv::Mat::zeros(240, 320, CV_8UC1);
  *tips = synth::DrawStickFigure(pose, g, &m);
  return m;
}

void ExpectNear(const label::LabelledFrame& f, Extremity e, cv::Point2d tip, double px) {
  const auto& l = f.labels[static_cast<size_t>(e)];
  ASSERT_TRUE(l.present) << label::kExtremityNames[static_cast<size_t>(e)];
  EXPECT_LT(std::hypot(static_cast<double>(l.position.x) - tip.x, static_cast<double>(l.position.y) - tip.y), px)
      << label::kExtremityNames[static_cast<size_t>(e)] << " at " << l.position.x << "," << l.position.y;
}

// Within `px` of each tip: 6 px is the tip itself; 13 px (the head's radius at 200 px) is still
// on the right extremity.
void ExpectStar(const label::LabelledFrame& f, const synth::StickFigureTips& t, double px = 6) {
  ExpectNear(f, Extremity::kHead, t.head, px);
  ExpectNear(f, Extremity::kLeftHand, t.left_hand, px);
  ExpectNear(f, Extremity::kRightHand, t.right_hand, px);
  ExpectNear(f, Extremity::kLeftFoot, t.left_foot, px);
  ExpectNear(f, Extremity::kRightFoot, t.right_foot, px);
}

TEST(IntraLabeller, StarManLabelsAllFive) {
  synth::StickFigureTips tips;
  const cv::Mat m = Figure("star", &tips);
  // The figure faces the camera: its left hand is on the image's right.
  ASSERT_GT(tips.left_hand.x, tips.right_hand.x);
  IntraLabeller labeller{IntraLabelOptions{}};
  ASSERT_TRUE(labeller.Validate().ok());
  label::LabelledFrame f;
  ASSERT_TRUE(labeller.Run(m, 0, &f).ok());
  EXPECT_EQ(f.configuration, label::Configuration::kHeadHandHandFootFoot);
  EXPECT_EQ(f.reliability, 10);
  ExpectStar(f, tips);
}

TEST(IntraLabeller, HoleGivesOneLoopAndStillLabels) {
  synth::StickFigureTips tips;
  cv::Mat m = Figure("star", &tips);
  cv::circle(m, cv::Point(160, 85), 8, cv::Scalar(0), cv::FILLED);
  IntraLabeller labeller{IntraLabelOptions{}};
  label::LabelledFrame f;
  ASSERT_TRUE(labeller.Run(m, 0, &f).ok());
  EXPECT_EQ(f.loops, 1);
  EXPECT_EQ(labeller.features().loops, 1);
  // The hole moves the geodesic maxima a little (thesis Fig. 2.20), not off their extremity.
  ExpectStar(f, tips, 13);
}

TEST(IntraLabeller, EmptyMaskHasNoLabels) {
  IntraLabeller labeller{IntraLabelOptions{}};
  label::LabelledFrame f;
  ASSERT_TRUE(labeller.Run(cv::Mat::zeros(60, 80, CV_8UC1), 4, &f).ok());
  EXPECT_EQ(f.frame, 4);
  EXPECT_EQ(f.configuration, label::Configuration::kNone);
  for (const auto& l : f.labels) EXPECT_FALSE(l.present);
  EXPECT_FALSE(labeller.Run(cv::Mat::zeros(60, 80, CV_32FC1), 5, &f).ok());
}

// Thresholds at the measured figures (docs/ACCURACY.md) plus a margin of a few frames, so a
// regression of the labeller fails here.
TEST(IntraAccuracy, CleanFrontalSequences) {
  const auto dir = test::MakeTempDir("intra_accuracy");
  struct Case {
    const char* motion;
    double max_average;        // label level, %
    double max_class_average;  // left/right swaps forgiven, %
  };
  for (const Case& c : {Case{"wave", 2.0, 2.0}, Case{"wheelchair", 3.0, 3.0}, Case{"jumping_jacks", 3.0, 3.0}}) {
    synth::SequenceOptions o;
    o.motion = c.motion;
    o.camera.image_size = cv::Size(320, 240);
    o.max_frames = 60;
    ASSERT_TRUE(synth::RenderSequence(o, dir / c.motion).ok()) << c.motion;
    auto r = EvaluateIntraLabelling(dir / c.motion / "front", IntraLabelOptions{}, eval::EvalOptions{});
    ASSERT_TRUE(r.ok()) << r.status().message();
    std::printf("%-14s average error %.1f %% (class %.1f %%), mean RC %.2f\n", c.motion,
                r->report.average_error_rate_percent, r->report.average_class_error_rate_percent, r->mean_reliability);
    EXPECT_EQ(r->report.frames, 60);
    EXPECT_LE(r->report.average_error_rate_percent, c.max_average) << c.motion;
    EXPECT_LE(r->report.average_class_error_rate_percent, c.max_class_average) << c.motion;
  }
  std::filesystem::remove_all(dir);
}

TEST(IntraAccuracy, MissingViewIsANamedError) {
  auto r = EvaluateIntraLabelling("/nonexistent/view", IntraLabelOptions{}, eval::EvalOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("/nonexistent/view"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::pipeline
