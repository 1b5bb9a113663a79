// The segmenter's own mask operations against OpenCV's on random masks: square erosion and
// dilation, the largest 8-connected blob, and hole filling (4-connected background regions
// that do not reach the border).
#include "mask_ops.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace geomocap::segment::detail {
namespace {

cv::Mat RandomMask(int rows, int cols, double density, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(density);
  cv::Mat m(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) m.at<uint8_t>(y, x) = on(rng) ? 255 : 0;
  }
  // Blobs of several sizes, not just salt.
  cv::Mat grown;
  cv::dilate(m, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  return grown;
}

int Differences(const cv::Mat& a, const cv::Mat& b) { return cv::countNonZero(a != b); }

TEST(MaskOps, SquareErosionAndDilationEqualOpenCv) {
  std::vector<uint8_t> scratch;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const cv::Mat m = RandomMask(37 + static_cast<int>(seed), 53, 0.08 * seed, seed);
    for (int r = 1; r <= 3; ++r) {
      const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1));
      cv::Mat want, got = m.clone();
      cv::erode(m, want, k);
      ErodeRect(got, r, &scratch);
      EXPECT_EQ(Differences(got, want), 0) << "erode seed " << seed << " radius " << r;
      got = m.clone();
      cv::dilate(m, want, k);
      DilateRect(got, r, &scratch);
      EXPECT_EQ(Differences(got, want), 0) << "dilate seed " << seed << " radius " << r;
    }
  }
  // On a region of interest the pixels around it take no part, as for an isolated image.
  cv::Mat big = RandomMask(60, 60, 0.3, 9), want;
  cv::Mat roi = big(cv::Rect(10, 12, 30, 25));
  const cv::Mat isolated = roi.clone();
  cv::erode(isolated, want, cv::Mat());
  ErodeRect(roi, 1, &scratch);
  EXPECT_EQ(Differences(roi, want), 0);
}

TEST(MaskOps, LargestBlobEqualsConnectedComponents) {
  RunLabeller labeller;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    cv::Mat m = RandomMask(64, 80, 0.02 * seed, seed * 7);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
    int best = 0;
    for (int l = 1; l < n; ++l) {
      if (best == 0 || stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = l;
    }
    const BlobStats blob = labeller.LargestBlob(m, true);
    ASSERT_GT(best, 0);
    EXPECT_EQ(blob.components, n - 1) << "seed " << seed;
    EXPECT_EQ(blob.area, stats.at<int>(best, cv::CC_STAT_AREA)) << "seed " << seed;
    EXPECT_EQ(blob.box, cv::Rect(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                                 stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT)));
    // keep_only leaves exactly the largest component (ties: any one of equal area will do).
    EXPECT_EQ(cv::countNonZero(m), blob.area);
    EXPECT_EQ(cv::connectedComponents(m, labels, 8, CV_32S), 2);
  }
  cv::Mat empty = cv::Mat::zeros(10, 10, CV_8UC1);
  EXPECT_EQ(labeller.LargestBlob(empty, true).area, 0);
}

TEST(MaskOps, FillHolesFillsSmallEnclosedRegionsOnly) {
  RunLabeller labeller;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    cv::Mat m = RandomMask(50, 70, 0.1 + 0.05 * seed, seed * 13);
    const long max_area = 6;
    // Reference: 4-connected components of the background, kept open when they touch the
    // border or are larger than max_area.
    cv::Mat inverse = m == 0, labels, stats, centroids, want = m.clone();
    const int n = cv::connectedComponentsWithStats(inverse, labels, stats, centroids, 4, CV_32S);
    long want_filled = 0;
    for (int l = 1; l < n; ++l) {
      const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
      const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
      const bool touches = x == 0 || y == 0 || x + w == m.cols || y + h == m.rows;
      if (touches || stats.at<int>(l, cv::CC_STAT_AREA) > max_area) continue;
      want.setTo(255, labels == l);
      want_filled += stats.at<int>(l, cv::CC_STAT_AREA);
    }
    EXPECT_EQ(labeller.FillHoles(m, max_area), want_filled) << "seed " << seed;
    EXPECT_EQ(Differences(m, want), 0) << "seed " << seed;
  }
}

}  // namespace
}  // namespace geomocap::segment::detail
