// The silhouette as horizontal runs: the largest 8-connected component of a mask.
//
// Every later step of crucial-point extraction works on runs ("slices", thesis 2.3.2): the
// centre of gravity is a sum over runs, the O(N) geodesic pass walks runs, and membership tests
// are a binary search in one row. Labelling runs with a union-find over neighbouring rows costs
// one pass over the pixels, the same order as cv::connectedComponents but without a label image.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace geomocap::features {

// A horizontal run of foreground pixels: row y, columns [x0, x1] inclusive (image pixels).
struct Run {
  int32_t y = 0;
  int32_t x0 = 0;
  int32_t x1 = 0;
  int32_t length() const { return x1 - x0 + 1; }
};

// The kept component, as runs in row-major order (by y, then x).
struct RunSilhouette {
  cv::Size image_size;
  std::vector<Run> runs;
  // Runs of row y are runs[row_begin[y - top] .. row_begin[y - top + 1]); rows from `top`
  // to `bottom` inclusive. Empty when the mask has no foreground.
  std::vector<int32_t> row_begin;
  int top = 0;
  int bottom = -1;
  long area = 0;                  // pixels of the kept component
  cv::Rect bounding_box;          // of the kept component, image pixels
  int component_count = 0;        // 8-connected components in the mask
  int dropped_components = 0;     // component_count - 1 when non-empty
  long dropped_area = 0;          // pixels in the dropped components

  bool empty() const { return runs.empty(); }
  // Index of the run containing (x, y), or -1.
  int FindRun(int x, int y) const;
  bool Contains(int x, int y) const { return FindRun(x, y) >= 0; }
  // Runs of row y as an index range [begin, end); empty range outside [top, bottom].
  void RowRange(int y, int* begin, int* end) const;
};

// Reusable buffers for ExtractLargestComponent; sized by the first frames, then stable.
struct SilhouetteContext {
  std::vector<Run> all_runs;
  std::vector<int32_t> parent;   // union-find over all_runs
  std::vector<long> root_area;
  std::vector<int32_t> row_first_run;  // index in all_runs of each image row's first run
};

// Keeps the largest 8-connected component of `mask` (CV_8UC1, non-zero = person). Ties are
// broken by the component whose first run comes first in row-major order, so the result does
// not depend on anything but the mask. An empty mask gives an empty RunSilhouette.
// Precondition: mask is CV_8UC1 and continuous or not (any step works).
void ExtractLargestComponent(const cv::Mat& mask, SilhouetteContext* context, RunSilhouette* out);

// Writes the silhouette as a CV_8UC1 mask (255 inside, 0 outside) of its image size.
void Rasterize(const RunSilhouette& silhouette, cv::Mat* mask);

}  // namespace geomocap::features
