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

// Hysteresis: a component is kept whole when any of its pixels is a seed, cleared otherwise.
TEST(MaskOps, KeepSeededKeepsWholeComponentsThatHoldASeed) {
  RunLabeller labeller;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    cv::Mat m = RandomMask(50, 70, 0.03 * seed, seed * 11);
    cv::Mat seeds = RandomMask(50, 70, 0.004, seed * 13) & m;
    cv::Mat labels;
    const int n = cv::connectedComponents(m, labels, 8, CV_32S);
    std::vector<uint8_t> seeded(static_cast<size_t>(n), 0);
    for (int y = 0; y < m.rows; ++y) {
      for (int x = 0; x < m.cols; ++x) {
        if (seeds.at<uint8_t>(y, x)) seeded[static_cast<size_t>(labels.at<int>(y, x))] = 1;
      }
    }
    cv::Mat want = cv::Mat::zeros(m.size(), CV_8UC1);
    for (int y = 0; y < m.rows; ++y) {
      for (int x = 0; x < m.cols; ++x) {
        const int l = labels.at<int>(y, x);
        if (l > 0 && seeded[static_cast<size_t>(l)]) want.at<uint8_t>(y, x) = 255;
      }
    }
    cv::Mat got = m.clone();
    const long kept = labeller.KeepSeeded(got, seeds);
    EXPECT_EQ(Differences(got, want), 0) << "seed " << seed;
    EXPECT_EQ(kept, cv::countNonZero(want));
  }
}

// The largest blob keeps the blobs within the gap (a fraction of its height) and above the
// minimum area; farther or smaller ones go.
TEST(MaskOps, LargestBlobJoinsNearBlobs) {
  RunLabeller labeller;
  cv::Mat m = cv::Mat::zeros(120, 120, CV_8UC1);
  m(cv::Rect(40, 10, 20, 100)).setTo(255);  // the body, 100 px tall
  m(cv::Rect(63, 30, 8, 8)).setTo(255);     // 3 px gap: joined (gap 0.04 x 100 = 4 px)
  m(cv::Rect(20, 50, 6, 6)).setTo(255);     // 14 px gap: dropped
  m(cv::Rect(62, 90, 1, 1)).setTo(255);     // 2 px away but 1 pixel: below the minimum area
  cv::Mat got = m.clone();
  const BlobStats b = labeller.LargestBlob(got, true, 0.04, 0.01);
  EXPECT_EQ(b.joined, 1);
  EXPECT_EQ(b.components, 4);
  EXPECT_EQ(b.area, 20 * 100 + 64);
  EXPECT_EQ(b.box, cv::Rect(40, 10, 31, 100));
  EXPECT_EQ(cv::countNonZero(got), 20 * 100 + 64);
  EXPECT_EQ(got.at<uint8_t>(50, 22), 0);
  // The gap is Euclidean: a blob 3 px right and 3 px below the body's corner is 4.2 px away.
  cv::Mat corner = cv::Mat::zeros(120, 120, CV_8UC1);
  corner(cv::Rect(40, 10, 20, 100)).setTo(255);
  corner(cv::Rect(62, 111, 5, 5)).setTo(255);  // dx 3, dy 2 from (59, 109): 3.6 px
  corner(cv::Rect(62, 112, 5, 5)).setTo(0);
  got = corner.clone();
  EXPECT_EQ(labeller.LargestBlob(got, true, 0.04, 0.001).joined, 1);
  got = corner.clone();
  EXPECT_EQ(labeller.LargestBlob(got, true, 0.03, 0.001).joined, 0);
}

// A hole above the size limit is filled when its mean score is high enough.
TEST(MaskOps, FillHolesBySizeOrByScore) {
  RunLabeller labeller;
  cv::Mat m(60, 60, CV_8UC1, cv::Scalar(255));
  m(cv::Rect(10, 10, 10, 10)).setTo(0);  // 100 px, scored 3 per pixel
  m(cv::Rect(35, 35, 10, 10)).setTo(0);  // 100 px, scored 1 per pixel
  m(cv::Rect(5, 45, 2, 2)).setTo(0);     // 4 px: small enough whatever its score
  const RunScore score = [](int y, int x0, int x1) { return (y < 30 ? 3.0 : 1.0) * (x1 - x0); };
  cv::Mat got = m.clone();
  EXPECT_EQ(labeller.FillHoles(got, 10, score, 2.0), 104);
  EXPECT_EQ(got.at<uint8_t>(15, 15), 255);
  EXPECT_EQ(got.at<uint8_t>(40, 40), 0);
  got = m.clone();
  EXPECT_EQ(labeller.FillHoles(got, 10), 4);
}

}  // namespace
}  // namespace geomocap::segment::detail
