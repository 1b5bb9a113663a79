#include "geomocap/synth/stick_figure.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/test_paths.h"

namespace geomocap::synth {
namespace {

TEST(StickFigure, TipsLieOnTheSilhouetteBorderAndSidesFollowTheSubject) {
  for (const char* name : {"stand", "star", "t_pose", "wave", "arms_up", "jump", "kick", "crouch"}) {
    StickFigurePose pose;
    ASSERT_TRUE(NamedStickFigurePose(name, &pose));
    StickFigureGeometry g;
    g.height_px = 340;
    g.pelvis = {320, 290};
    cv::Mat m = cv::Mat::zeros(480, 640, CV_8UC1);
    const StickFigureTips t = DrawStickFigure(pose, g, &m);
    // Each tip is on the silhouette or within 2 px of it (the end of a round cap).
    cv::Mat dist;
    cv::distanceTransform(m == 0, dist, cv::DIST_L2, 3);
    for (const cv::Point2d& tip : {t.head, t.left_hand, t.right_hand, t.left_foot, t.right_foot}) {
      ASSERT_TRUE(cv::Rect(0, 0, m.cols, m.rows).contains(cv::Point(tip))) << name;
      EXPECT_LE(dist.at<float>(cv::Point(tip)), 2.0f) << name;
    }
    // The subject faces the camera: their left hand is on the image's right.
    EXPECT_GT(t.left_hand.x, t.right_hand.x) << name;
    EXPECT_GT(t.left_foot.x, t.right_foot.x) << name;
    EXPECT_LT(t.head.y, t.left_foot.y) << name;
  }
  StickFigurePose unused;
  EXPECT_FALSE(NamedStickFigurePose("moonwalk", &unused));
}

TEST(StickFigure, StandingHeightMatchesTheGeometry) {
  StickFigurePose pose;  // stand
  pose.left_thigh = pose.right_thigh = pose.left_shin = pose.right_shin = 0;
  StickFigureGeometry g;
  g.height_px = 300;
  g.pelvis = {200, 200};
  cv::Mat m = cv::Mat::zeros(400, 400, CV_8UC1);
  DrawStickFigure(pose, g, &m);
  const cv::Rect box = cv::boundingRect(m);
  EXPECT_NEAR(box.height, 300, 6);
}

// The bundled sample masks are what examples/sample_masks/make_sample_masks draws.
TEST(SampleMasks, BundledMasksArePresentAndBinary) {
  const auto dir = test::SourceDir() / "examples" / "sample_masks" / "masks";
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const cv::Mat m = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(m.empty()) << e.path();
    ASSERT_EQ(m.type(), CV_8UC1);
    EXPECT_EQ(cv::countNonZero((m != 0) & (m != 255)), 0) << e.path();
    ++n;
  }
  EXPECT_EQ(n, 48u);
}

}  // namespace
}  // namespace geomocap::synth
