#include "geomocap/features/contour.h"

#include <random>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "support/shapes.h"

namespace geomocap::features {
namespace {

std::vector<cv::Point> Trace(const cv::Mat& mask) {
  SilhouetteContext ctx;
  RunSilhouette s;
  ExtractLargestComponent(mask, &ctx, &s);
  std::vector<cv::Point> c;
  TraceOuterContour(mask, s, &c);
  return c;
}

bool EightAdjacent(cv::Point a, cv::Point b) {
  return a != b && std::abs(a.x - b.x) <= 1 && std::abs(a.y - b.y) <= 1;
}

// Twice the signed area of the contour polygon (shoelace); positive = clockwise on screen.
double SignedArea2(const std::vector<cv::Point>& c) {
  double a = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const cv::Point p = c[i], q = c[(i + 1) % c.size()];
    a += static_cast<double>(p.x) * q.y - static_cast<double>(q.x) * p.y;
  }
  return a;
}

TEST(Contour, RectangleStartsTopLeftAndRunsClockwise) {
  cv::Mat m = cv::Mat::zeros(20, 30, CV_8UC1);
  cv::rectangle(m, cv::Rect(5, 4, 10, 6), 255, cv::FILLED);
  const auto c = Trace(m);
  ASSERT_EQ(c.size(), static_cast<size_t>(2 * (10 + 6) - 4));
  EXPECT_EQ(c.front(), cv::Point(5, 4));
  EXPECT_EQ(c[1], cv::Point(6, 4));  // along the top edge to the right first
  EXPECT_GT(SignedArea2(c), 0);
}

TEST(Contour, SinglePixelAndEmpty) {
  cv::Mat m = cv::Mat::zeros(5, 5, CV_8UC1);
  EXPECT_TRUE(Trace(m).empty());
  m.at<uint8_t>(2, 3) = 255;
  const auto c = Trace(m);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0], cv::Point(3, 2));
}

TEST(Contour, OnePixelLineIsWalkedOutAndBack) {
  cv::Mat m = cv::Mat::zeros(5, 12, CV_8UC1);
  cv::line(m, cv::Point(2, 2), cv::Point(9, 2), 255);
  const auto c = Trace(m);
  EXPECT_EQ(c.size(), 14u);  // 8 pixels: 2 * 8 - 2 visits
  EXPECT_EQ(c.front(), cv::Point(2, 2));
  EXPECT_EQ(c[7], cv::Point(9, 2));
}

TEST(Contour, WholeImageFollowsTheImageBorder) {
  const cv::Mat m(12, 15, CV_8UC1, cv::Scalar(255));
  const auto c = Trace(m);
  EXPECT_EQ(c.size(), static_cast<size_t>(2 * (12 + 15) - 4));
  for (const cv::Point& p : c) EXPECT_TRUE(p.x == 0 || p.y == 0 || p.x == 14 || p.y == 11);
}

TEST(Contour, IgnoresHolesAndOtherBlobs) {
  const test::RingInfo ring = test::SquareRing(40, 8);
  cv::Mat m = ring.mask.clone();
  cv::circle(m, cv::Point(20, 20), 3, 255, cv::FILLED);  // a blob inside the hole
  const auto c = Trace(m);
  for (const cv::Point& p : c) EXPECT_FALSE(ring.hole.contains(p));
  EXPECT_EQ(c.size(), static_cast<size_t>(4 * (36 - 1)));
}

// Against OpenCV's border following (Suzuki): the same pixels, every step 8-adjacent, the same
// number of visits, on random shapes including ones that touch the image border.
TEST(Contour, MatchesFindContoursOnRandomShapes) {
  std::mt19937 rng(17);
  for (int t = 0; t < 80; ++t) {
    const cv::Mat m = t % 4 == 0 ? test::RandomNoise(cv::Size(30, 25), rng, 0.6)
                                 : test::RandomBlob(cv::Size(70, 60), rng, 2 + t % 6);
    SilhouetteContext ctx;
    RunSilhouette s;
    ExtractLargestComponent(m, &ctx, &s);
    if (s.empty()) continue;
    cv::Mat kept;
    Rasterize(s, &kept);
    std::vector<cv::Point> c;
    TraceOuterContour(m, s, &c);
    std::vector<std::vector<cv::Point>> cv_contours;
    cv::findContours(kept, cv_contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    ASSERT_EQ(cv_contours.size(), 1u);
    const auto& ref = cv_contours[0];
    ASSERT_EQ(c.size(), ref.size()) << "trial " << t;
    auto key = [](cv::Point p) { return std::pair(p.y, p.x); };
    std::set<std::pair<int, int>> mine, theirs;
    for (const auto& p : c) mine.insert(key(p));
    for (const auto& p : ref) theirs.insert(key(p));
    EXPECT_EQ(mine, theirs) << "trial " << t;
    if (c.size() > 1) {
      for (size_t i = 0; i < c.size(); ++i) ASSERT_TRUE(EightAdjacent(c[i], c[(i + 1) % c.size()])) << "trial " << t;
    }
  }
}

}  // namespace
}  // namespace geomocap::features
