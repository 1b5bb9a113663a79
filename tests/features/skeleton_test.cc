// Robust skeletons (thesis 2.4.1-2.4.2): homotopic one-pixel thinning, selective pruning, loops,
// the geodesic skeleton maps and the torso axis, on silhouettes whose answer is known.
#include "geomocap/features/skeleton.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomocap/synth/stick_figure.h"
#include "support/shapes.h"

namespace geomocap::features {
namespace {

// Reference Euler number: 8-components of the foreground minus holes (4-components of the
// background that do not touch the image border), with OpenCV's labelling.
int ReferenceEuler(const cv::Mat& mask) {
  cv::Mat fg = mask != 0, padded, labels;
  const int components = cv::connectedComponents(fg, labels, 8, CV_32S) - 1;
  cv::copyMakeBorder(fg, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  const int background = cv::connectedComponents(padded == 0, labels, 4, CV_32S) - 1;
  return components - (background - 1);
}

bool HasTwoByTwoBlock(const cv::Mat& m) {
  for (int y = 0; y + 1 < m.rows; ++y) {
    for (int x = 0; x + 1 < m.cols; ++x) {
      if (m.at<uint8_t>(y, x) && m.at<uint8_t>(y, x + 1) && m.at<uint8_t>(y + 1, x) && m.at<uint8_t>(y + 1, x + 1)) return true;
    }
  }
  return false;
}

cv::Mat Figure(const std::string& pose_name, synth::StickFigureTips* tips = nullptr) {
  synth::StickFigurePose pose;
  EXPECT_TRUE(synth::NamedStickFigurePose(pose_name, &pose));
  synth::StickFigureGeometry g;
  g.height_px = 200;
  g.pelvis = {160, 125};
  cv::Mat m = cv::Mat::zeros(240, 320, CV_8UC1);
  const auto t = synth::DrawStickFigure(pose, g, &m);
  if (tips) *tips = t;
  return m;
}

std::vector<cv::Mat> TestSet() {
  std::vector<cv::Mat> set;
  for (const char* p : {"stand", "star", "t_pose", "wave", "arms_up", "jump", "kick", "crouch"}) set.push_back(Figure(p));
  set.push_back(test::LShape(80, 12).mask);
  set.push_back(test::UShape(90, 80, 15, 20).mask);
  set.push_back(test::Comb(120, 80, 5, 8, 20).mask);
  set.push_back(test::SquareRing(80, 15).mask);
  set.push_back(test::Hand(160).mask);
  set.push_back(test::Spiral(64, 3).mask);
  std::mt19937 rng(7);
  for (int i = 0; i < 12; ++i) set.push_back(test::RandomBlob(cv::Size(160, 120), rng, 1 + i % 4));
  cv::Mat holed = Figure("star");
  cv::circle(holed, cv::Point(160, 90), 8, cv::Scalar(0), cv::FILLED);
  cv::circle(holed, cv::Point(160, 60), 1, cv::Scalar(0), cv::FILLED);
  set.push_back(holed);
  return set;
}

TEST(Thinning, EulerNumberMatchesReference) {
  for (const cv::Mat& m : TestSet()) EXPECT_EQ(EulerNumber8(m), ReferenceEuler(m));
  EXPECT_EQ(EulerNumber8(cv::Mat::zeros(5, 5, CV_8UC1)), 0);
  EXPECT_EQ(EulerNumber8(test::SquareRing(40, 5).mask), 0);
}

TEST(Thinning, PreservesHomotopyAndIsOnePixelThickOnTheTestSet) {
  ThinningContext ctx;
  cv::Mat skeleton, again;
  int index = 0;
  for (const cv::Mat& m : TestSet()) {
    ThinHomotopic(m, &skeleton, &ctx);
    EXPECT_EQ(EulerNumber8(skeleton), EulerNumber8(m)) << "shape " << index;
    EXPECT_EQ(ReferenceEuler(skeleton), ReferenceEuler(m)) << "shape " << index;
    EXPECT_FALSE(HasTwoByTwoBlock(skeleton)) << "shape " << index;
    EXPECT_EQ(cv::countNonZero(skeleton & (m == 0)), 0) << "shape " << index << ": skeleton outside the shape";
    // Idempotent: a skeleton has nothing left to thin.
    ThinHomotopic(skeleton, &again, &ctx);
    EXPECT_EQ(cv::countNonZero(again != skeleton), 0) << "shape " << index;
    ++index;
  }
}

TEST(Thinning, BarBecomesItsMedialLine) {
  cv::Mat bar = cv::Mat::zeros(40, 100, CV_8UC1), skeleton;
  cv::rectangle(bar, cv::Rect(10, 15, 80, 11), cv::Scalar(255), cv::FILLED);  // rows 15-25
  ThinningContext ctx;
  ThinHomotopic(bar, &skeleton, &ctx);
  // The long middle part of the skeleton lies on row 20, the bar's middle row.
  for (int x = 30; x < 70; ++x) {
    EXPECT_EQ(skeleton.at<uint8_t>(20, x), 255) << x;
    EXPECT_EQ(cv::countNonZero(skeleton.col(x)), 1) << x;
  }
}

TEST(Pruning, KeepsExactlyTheCrucialPointBranches) {
  // A comb with five teeth and a noisy bump: keep three teeth, the others disappear whole.
  test::CombInfo comb = test::Comb(160, 90, 5, 10, 20);
  ThinningContext ctx;
  cv::Mat skeleton;
  ThinHomotopic(comb.mask, &skeleton, &ctx);
  const auto ends_before = SkeletonEndPoints(skeleton);
  ASSERT_GE(ends_before.size(), 6u);  // five teeth + base ends at least
  // Keep the skeleton pixel nearest to teeth 0, 2 and 4.
  std::vector<cv::Point> keep;
  for (int t : {0, 2, 4}) {
    cv::Point best(-1, -1);
    double best_d = 1e9;
    for (const cv::Point& e : ends_before) {
      const double d = cv::norm(e - comb.tips[static_cast<size_t>(t)]);
      if (d < best_d) best_d = d, best = e;
    }
    ASSERT_LT(best_d, 10.0);
    keep.push_back(best);
  }
  std::vector<int32_t> stack;
  PruneSelectively(keep, &skeleton, &stack);
  const auto ends = SkeletonEndPoints(skeleton);
  ASSERT_EQ(ends.size(), keep.size());
  for (const cv::Point& k : keep) EXPECT_NE(std::find(ends.begin(), ends.end(), k), ends.end());
  EXPECT_EQ(EulerNumber8(skeleton), 1);
  // Teeth 1 and 3 are gone above the base.
  for (int t : {1, 3}) {
    const cv::Point tip = comb.tips[static_cast<size_t>(t)];
    EXPECT_EQ(cv::countNonZero(skeleton(cv::Rect(tip.x - 6, tip.y, 13, 30))), 0) << "tooth " << t;
  }
}

TEST(Pruning, LoopsSurviveWithoutAnyKeptPoint) {
  cv::Mat skeleton;
  ThinningContext ctx;
  ThinHomotopic(test::SquareRing(80, 15).mask, &skeleton, &ctx);
  const int before = cv::countNonZero(skeleton);
  std::vector<int32_t> stack;
  PruneSelectively({}, &skeleton, &stack);
  EXPECT_GT(cv::countNonZero(skeleton), before / 2);
  EXPECT_EQ(EulerNumber8(skeleton), 0);
  EXPECT_TRUE(SkeletonEndPoints(skeleton).empty());
}

struct Analysed {
  Candidates candidates;
  SkeletonResult result;
  IntraFeatures features;
};

void Analyse(const cv::Mat& mask, Analysed* a) {
  ExtractionOptions eo;
  eo.mode = ExtractionMode::kIntra;
  Extractor extractor(eo);
  ASSERT_TRUE(extractor.Run(mask, &a->candidates).ok());
  SkeletonAnalyzer analyzer(SkeletonOptions{});
  ASSERT_TRUE(analyzer.Validate().ok());
  analyzer.Run(a->candidates, 0, &a->result, &a->features);
}

TEST(SkeletonAnalyzer, StarManHasFiveBranchesAndConsistentMaps) {
  synth::StickFigureTips tips;
  const cv::Mat m = Figure("star", &tips);
  Analysed a;
  Analyse(m, &a);
  ASSERT_EQ(a.features.size(), 5);
  EXPECT_EQ(a.features.loops, 0);
  EXPECT_EQ(a.result.euler, 1);
  // Pruned: exactly one end per crucial point.
  const auto ends = SkeletonEndPoints(a.result.pruned);
  EXPECT_EQ(ends.size(), 5u);
  for (const cv::Point& an : a.result.anchors) EXPECT_NE(std::find(ends.begin(), ends.end(), an), ends.end());
  // Maps: symmetric, zero diagonal, at least the straight line, at most twice it on a star.
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a.features.Geodesic(i, i), 0.f);
    for (int j = 0; j < 5; ++j) {
      EXPECT_NEAR(a.features.Geodesic(i, j), a.features.Geodesic(j, i), 1e-3f);
      if (i == j) continue;
      const auto& p = a.features.points[static_cast<size_t>(i)].position;
      const auto& q = a.features.points[static_cast<size_t>(j)].position;
      const float straight = std::hypot(p.x - q.x, p.y - q.y);
      EXPECT_GE(a.features.Geodesic(i, j), straight * 0.98f);
      EXPECT_LE(a.features.Geodesic(i, j), straight * 2.0f);
    }
    EXPECT_TRUE(std::isfinite(a.features.from_cog[static_cast<size_t>(i)]));
  }
  // Upright torso: the axis is within 10 degrees of vertical.
  ASSERT_TRUE(a.features.torso_valid);
  EXPECT_LT(std::abs(std::abs(std::cos(a.features.torso_angle))), std::sin(10.0f * 3.14159265f / 180.f));
}

TEST(SkeletonAnalyzer, HoleGivesOneLoopAndSpecksAreFilled) {
  cv::Mat m = Figure("star");
  cv::circle(m, cv::Point(160, 90), 8, cv::Scalar(0), cv::FILLED);  // ~200 px hole in the chest
  cv::circle(m, cv::Point(150, 130), 1, cv::Scalar(0), cv::FILLED);  // a 5 px speck
  Analysed a;
  Analyse(m, &a);
  EXPECT_EQ(a.features.loops, 1);
  EXPECT_EQ(a.result.filled_holes, 1);
  EXPECT_EQ(EulerNumber8(a.result.pruned), 0);
  EXPECT_EQ(a.features.size(), 5);
}

TEST(SkeletonAnalyzer, EmptyAndTinyMasksHaveDefinedOutput) {
  Analysed a;
  Analyse(cv::Mat::zeros(60, 80, CV_8UC1), &a);
  EXPECT_EQ(a.features.size(), 0);
  EXPECT_TRUE(a.features.geodesic.empty());
  cv::Mat dot = cv::Mat::zeros(60, 80, CV_8UC1);
  dot.at<uint8_t>(30, 40) = 255;
  Analyse(dot, &a);
  EXPECT_LE(a.features.size(), 1);
  EXPECT_EQ(cv::countNonZero(a.result.pruned), 1);
}

TEST(SkeletonMaps, OneTilePerPointPlusTheCogColouredByDistance) {
  Analysed a;
  Analyse(Figure("star"), &a);
  ASSERT_EQ(a.features.size(), 5);
  const cv::Mat panel = DrawSkeletonMaps(a.result, a.features);
  ASSERT_EQ(panel.type(), CV_8UC3);
  const int tile = panel.cols / 6;
  ASSERT_EQ(panel.cols, 6 * tile);
  const cv::Rect box = cv::boundingRect(a.result.silhouette);
  EXPECT_GE(tile, box.width);
  // In each point's tile, its own skeleton end is the map's minimum (JET blue) and some
  // skeleton pixel is the maximum (red): the colour follows the distance from that source.
  for (int t = 0; t < 5; ++t) {
    const cv::Mat m = panel(cv::Rect(t * tile, 0, tile, panel.rows));
    int blue = 0, red = 0;
    for (int y = 0; y < m.rows; ++y) {
      for (int x = 0; x < m.cols; ++x) {
        const cv::Vec3b c = m.at<cv::Vec3b>(y, x);
        if (c[0] > 100 && c[1] < 40 && c[2] < 40) ++blue;
        if (c[2] > 100 && c[1] < 40 && c[0] < 40) ++red;
      }
    }
    EXPECT_GT(blue, 3) << "tile " << t;
    EXPECT_GT(red, 3) << "tile " << t;
  }
  Analysed empty;
  Analyse(cv::Mat::zeros(60, 80, CV_8UC1), &empty);
  EXPECT_FALSE(DrawSkeletonMaps(empty.result, empty.features).empty());
}

TEST(TorsoAxis, ErosionIsTheExactEuclideanDiscAndTheAxisFollowsATiltedBody) {
  // A tilted 40 x 160 bar with thin "arms": eroding by more than the arms' radius and less
  // than the bar's half width leaves the bar, whose principal axis is the tilt.
  for (double deg : {0.0, 20.0, -35.0, 90.0}) {
    cv::Mat m = cv::Mat::zeros(300, 300, CV_8UC1);
    const cv::RotatedRect body(cv::Point2f(150, 150), cv::Size2f(40, 160), static_cast<float>(deg));
    cv::Point2f corners[4];
    body.points(corners);
    std::vector<cv::Point> poly(corners, corners + 4);
    cv::fillConvexPoly(m, poly, cv::Scalar(255));
    cv::line(m, cv::Point(150, 150), cv::Point(20, 60), cv::Scalar(255), 5);
    const cv::Rect box = cv::boundingRect(m);
    TorsoOptions o;
    o.erosion_fraction = static_cast<float>(10.0 / box.height);
    TorsoContext ctx;
    const TorsoAxis axis = ComputeTorsoAxis(m, box, box.height, o, &ctx);
    ASSERT_TRUE(axis.valid) << deg;
    // What survives is what OpenCV's exact distance transform keeps at that radius.
    cv::Mat reference;
    cv::distanceTransform(m, reference, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    const long expected = cv::countNonZero(reference > axis.radius_px);
    EXPECT_NEAR(static_cast<double>(axis.area), static_cast<double>(expected), 0.01 * static_cast<double>(expected)) << deg;
    // The bar's long side is along (-sin, cos) of the RotatedRect angle in image coordinates.
    const double want = std::atan2(std::cos(deg * CV_PI / 180), -std::sin(deg * CV_PI / 180));
    double diff = std::fmod(std::abs(axis.angle_rad - want), CV_PI);
    diff = std::min(diff, CV_PI - diff);
    EXPECT_LT(diff, 3.0 * CV_PI / 180) << deg << " got " << axis.angle_rad * 180 / CV_PI;
    // On 4 x 4 cells: the same axis within a few degrees, the same head limit within a cell.
    TorsoOptions coarse = o;
    coarse.cell_px = 4;
    const TorsoAxis c = ComputeTorsoAxis(m, box, box.height, coarse, &ctx);
    ASSERT_TRUE(c.valid) << deg;
    double cdiff = std::fmod(std::abs(c.angle_rad - axis.angle_rad), CV_PI);
    cdiff = std::min(cdiff, CV_PI - cdiff);
    EXPECT_LT(cdiff, 4.0 * CV_PI / 180) << deg;
    EXPECT_NEAR(c.head_limit_y, axis.head_limit_y, 4.5) << deg;
    EXPECT_NEAR(c.centre.x, axis.centre.x, 3.0) << deg;
    EXPECT_NEAR(c.centre.y, axis.centre.y, 3.0) << deg;
  }
}

TEST(SkeletonOptions, Validity) {
  std::string why;
  EXPECT_TRUE(SkeletonOptions{}.IsValid(&why));
  SkeletonOptions bad;
  bad.torso.erosion_fraction = 0.7f;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("erosion"), std::string::npos);
  EXPECT_FALSE(SkeletonAnalyzer(bad).Validate().ok());
}

}  // namespace
}  // namespace geomocap::features
