// Binary mask operations for the segmenter's clean-up, written for masks of 0 / 255 and for
// reuse across frames: once the buffers have grown to a frame's needs nothing is allocated.
//
//   ErodeRect / DilateRect   square structuring element, as separable row and column passes
//                            that the compiler vectorises (OpenCV's general morphology allocates
//                            its filter engine per call)
//   RunLabeller              connected components over runs of equal pixels: union-find on the
//                            runs, not the pixels, so the cost follows the outline (a silhouette
//                            row holds a handful of runs), not the area
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>

namespace geomocap::segment::detail {

// In place on `mask` (CV_8UC1, any ROI): min / max over the (2r+1)^2 square; pixels outside the
// ROI do not take part (as OpenCV's default border for morphology). `scratch` is reused.
void ErodeRect(cv::Mat& mask, int radius, std::vector<uint8_t>* scratch);
void DilateRect(cv::Mat& mask, int radius, std::vector<uint8_t>* scratch);

struct Run {
  int y = 0, x0 = 0, x1 = 0;  // pixels [x0, x1) of row y
  int parent = 0;             // union-find over runs
};

struct BlobStats {
  long area = 0;       // the largest component's, plus the joined ones'
  cv::Rect box;        // around all of them
  int components = 0;  // of the labelled kind, in the whole image
  int joined = 0;      // components kept for being near the largest
};

// The sum of a per-pixel score over the pixels [x0, x1) of row y (of the mask given).
using RunScore = std::function<double(int y, int x0, int x1)>;
// Several such sums at once, added into sums[0 .. n).
using RunSums = std::function<void(int y, int x0, int x1, double* sums)>;

class RunLabeller {
 public:
  // The largest 8-connected component of non-zero pixels of `mask` (CV_8UC1, any ROI). With
  // `keep_only` the other components are cleared, except those of at least `join_min_area` x
  // its area within `join_gap` x its height of what is kept (Euclidean, pixel to pixel; 0:
  // none), or within `join_large_gap` x its height for those of at least `join_large_area` x
  // its area (0: no such rule). Returns the area and box of what is kept (in the ROI's
  // coordinates), area 0 when the mask is empty.
  BlobStats LargestBlob(cv::Mat& mask, bool keep_only, double join_gap = 0, double join_min_area = 0,
                        double join_large_area = 0, double join_large_gap = 0);
  // Fills the 4-connected zero regions of `mask` that do not touch the ROI's border and whose
  // area is at most `max_area` (holes in a silhouette), and, when `score` is given, the larger
  // ones whose mean score is at least `min_mean_score`. Returns the pixels filled.
  long FillHoles(cv::Mat& mask, long max_area, const RunScore& score = {}, double min_mean_score = 0);
  // Clears the 8-connected components of non-zero pixels of `mask` that hold no non-zero pixel
  // of `seeds` (same size; hysteresis). Returns the pixels kept.
  long KeepSeeded(cv::Mat& mask, const cv::Mat& seeds);
  // Clears the 8-connected components of non-zero pixels of `mask` for which `keep` is false,
  // given the component's totals of the `n` sums `add` adds up run by run. Returns the pixels
  // kept.
  long KeepIf(cv::Mat& mask, int n, const RunSums& add, const std::function<bool(const double* sums)>& keep);

 private:
  // Runs of pixels that are non-zero (`value` true) or zero, row by row; connectivity 8 or 4.
  void Label(const cv::Mat& mask, bool value, int connectivity);
  int Find(int r);

  std::vector<Run> runs_;
  std::vector<int> row_start_;  // index of each row's first run, plus one past the end
  std::vector<long> area_;      // per root run
  std::vector<uint8_t> flag_;   // per root run
  std::vector<double> score_;   // per root run
  std::vector<double> sums_;    // per root run, KeepIf's n sums
};

}  // namespace geomocap::segment::detail
