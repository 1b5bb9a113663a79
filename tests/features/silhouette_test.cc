#include "geomocap/features/silhouette.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "support/shapes.h"

namespace geomocap::features {
namespace {

RunSilhouette Extract(const cv::Mat& mask) {
  SilhouetteContext ctx;
  RunSilhouette s;
  ExtractLargestComponent(mask, &ctx, &s);
  return s;
}

TEST(Silhouette, EmptyMaskGivesEmptyResult) {
  const RunSilhouette s = Extract(cv::Mat::zeros(20, 30, CV_8UC1));
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.area, 0);
  EXPECT_EQ(s.component_count, 0);
  EXPECT_EQ(s.dropped_components, 0);
  EXPECT_FALSE(s.Contains(5, 5));
}

TEST(Silhouette, AllForegroundIsOneComponentTouchingEveryBorder) {
  const RunSilhouette s = Extract(cv::Mat(17, 23, CV_8UC1, cv::Scalar(255)));
  EXPECT_EQ(s.area, 17 * 23);
  EXPECT_EQ(s.component_count, 1);
  EXPECT_EQ(s.runs.size(), 17u);
  EXPECT_EQ(s.bounding_box, cv::Rect(0, 0, 23, 17));
}

TEST(Silhouette, SinglePixel) {
  cv::Mat m = cv::Mat::zeros(9, 9, CV_8UC1);
  m.at<uint8_t>(0, 8) = 1;  // any non-zero value is person, corner of the image
  const RunSilhouette s = Extract(m);
  EXPECT_EQ(s.area, 1);
  EXPECT_TRUE(s.Contains(8, 0));
  EXPECT_EQ(s.bounding_box, cv::Rect(8, 0, 1, 1));
}

TEST(Silhouette, KeepsLargestAndCountsDropped) {
  cv::Mat m = cv::Mat::zeros(60, 60, CV_8UC1);
  cv::rectangle(m, cv::Rect(5, 5, 10, 10), 255, cv::FILLED);    // 100 px
  cv::rectangle(m, cv::Rect(30, 30, 20, 20), 255, cv::FILLED);  // 400 px: kept
  m.at<uint8_t>(2, 50) = 255;                                   // 1 px
  const RunSilhouette s = Extract(m);
  EXPECT_EQ(s.area, 400);
  EXPECT_EQ(s.component_count, 3);
  EXPECT_EQ(s.dropped_components, 2);
  EXPECT_EQ(s.dropped_area, 101);
  EXPECT_EQ(s.bounding_box, cv::Rect(30, 30, 20, 20));
}

TEST(Silhouette, DiagonalTouchJoinsComponents) {
  cv::Mat m = cv::Mat::zeros(10, 10, CV_8UC1);
  cv::rectangle(m, cv::Rect(1, 1, 3, 3), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(4, 4, 3, 3), 255, cv::FILLED);  // touches (3,3) diagonally only
  const RunSilhouette s = Extract(m);
  EXPECT_EQ(s.component_count, 1);
  EXPECT_EQ(s.area, 18);
}

TEST(Silhouette, EqualAreasKeepTheFirstInRowMajorOrder) {
  cv::Mat m = cv::Mat::zeros(20, 20, CV_8UC1);
  cv::rectangle(m, cv::Rect(12, 2, 4, 4), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(2, 10, 4, 4), 255, cv::FILLED);
  const RunSilhouette s = Extract(m);
  EXPECT_EQ(s.bounding_box, cv::Rect(12, 2, 4, 4));
}

// Against OpenCV's labelling on random masks: same component count and the same kept pixels.
TEST(Silhouette, MatchesConnectedComponentsOnRandomMasks) {
  std::mt19937 rng(7);
  SilhouetteContext ctx;
  RunSilhouette s;
  cv::Mat kept;
  for (int trial = 0; trial < 60; ++trial) {
    const cv::Mat m = trial % 3 == 0 ? test::RandomNoise(cv::Size(37 + trial, 29), rng, 0.45)
                                     : test::RandomBlob(cv::Size(80, 64), rng, 2 + trial % 7);
    ExtractLargestComponent(m, &ctx, &s);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
    ASSERT_EQ(s.component_count, n - 1) << "trial " << trial;
    if (n == 1) {
      EXPECT_TRUE(s.empty());
      continue;
    }
    int best_area = 0;
    for (int l = 1; l < n; ++l) best_area = std::max(best_area, stats.at<int>(l, cv::CC_STAT_AREA));
    EXPECT_EQ(s.area, best_area) << "trial " << trial;
    Rasterize(s, &kept);
    // Every kept pixel carries one single OpenCV label of the largest area.
    const int label = labels.at<int>(s.runs.front().y, s.runs.front().x0);
    cv::Mat same = labels == label;
    EXPECT_EQ(cv::countNonZero(same != kept), 0) << "trial " << trial;
  }
}

TEST(Silhouette, FindRunAgreesWithRaster) {
  std::mt19937 rng(3);
  const cv::Mat m = test::RandomBlob(cv::Size(90, 70), rng, 9);
  const RunSilhouette s = Extract(m);
  cv::Mat kept;
  Rasterize(s, &kept);
  for (int y = -1; y <= m.rows; ++y) {
    for (int x = -1; x <= m.cols; ++x) {
      const bool inside = x >= 0 && y >= 0 && x < m.cols && y < m.rows && kept.at<uint8_t>(y, x) != 0;
      ASSERT_EQ(s.Contains(x, y), inside) << x << "," << y;
    }
  }
}

}  // namespace
}  // namespace geomocap::features
