// The segmenter's private state and the pieces its methods share (segmenter.cc drives a frame;
// wht.cc and gauss.cc hold the two methods of our own; mask_ops.h the binary clean-up).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include "geomocap/segment/segmenter.h"
#include "mask_ops.h"

namespace geomocap::segment {

namespace detail {
inline constexpr int kBlock = 4;
inline constexpr int kAdaptEvery = 4;
}  // namespace detail

// The per-pixel loops are written for the vectoriser; on x86-64 they are also built for AVX2
// (8 floats a step instead of SSE2's 4) and the loader picks the version the CPU runs.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define GEOMOCAP_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define GEOMOCAP_VECTOR_CLONES
#endif

struct Segmenter::State {
  cv::Size size;
  bool ready = false;
  cv::Mat plate;                   // CV_8UC3, as set (kMog2, kKnn: the gain's reference)
  cv::Mat background8;             // CV_8UC3, the model the tests read (a quarter of the bytes)
  cv::Mat background;              // CV_32FC3, where the slow adaptation accumulates
  // kWht
  std::vector<float> vert;         // one block row's vertical butterflies, 4 rows of n
  std::vector<uint8_t> block_fg;   // per block
  std::vector<uint8_t> block_shadow;  // per block: darkened background
  std::vector<uint8_t> near_shadow;   // per block: a shadow block within one block
  std::vector<uint8_t> any_fg, all_fg;  // per block: over its 3x3 neighbourhood
  int blocks_x = 0, blocks_y = 0;
  // kGauss (gauss.cc)
  cv::Mat excess;                  // CV_32FC1: per pixel, variance beyond the sensor noise (grey levels^2)
  cv::Mat luma_bg;                 // CV_32FC1: the background model's luma, refreshed as it adapts
  cv::Mat lo8, hi8;                // CV_8UC3: per channel, the model's bounds (gauss.cc, Bounds)
  cv::Mat luma, evidence, smooth;  // CV_32FC1 scratch
  cv::Mat strong, shadow, dark;    // CV_8UC1 scratch
  cv::Mat dark_ratio;              // CV_32FC1: a dark pixel's darkening ratio (kGauss shadows)
  cv::Mat previous;                // CV_8UC1: the last frame's silhouette grown by the prior radius
  bool has_previous = false;
  cv::Rect previous_box;           // the last frame's silhouette (not grown)
  std::vector<float> grid, samples;  // the sparse look at a frame: every grid pixel, those for the noise
  std::vector<float> box_scratch;
  std::vector<float> texture_row, channel_row;
  std::vector<uint8_t> bytes_scratch;
  // The lighting's local gain over the frame's (median) gain, on cells of gain_cell pixels:
  // a gradient turning across the room, a saturated wall that dims (gauss.cc, Sample).
  std::vector<double> cell_f, cell_m;
  std::vector<int> cell_n;
  std::vector<int> cell_hits, cell_clear, cell_points;  // the sparse look's hits per cell (gauss.cc, Sample)
  std::vector<float> cell_gain, cell_tmp, cell_row, gain_row, gain_row3;
  int gain_cell = 0, cells_x = 0, cells_y = 0;
  float noise_sigma = 0;           // this frame's sensor noise, grey levels
  int adapt_phase = 0;             // the rows the next adaptation step refreshes
  // kMog2, kKnn
  cv::Ptr<cv::BackgroundSubtractor> model;
  // every method
  std::vector<float> ratios;       // gain estimation
  cv::Mat raw, near, normalised;
  detail::RunLabeller labeller;
  std::vector<uint8_t> morph_scratch;
  std::vector<long> areas;         // recent blob areas (ring)
  std::vector<long> recent;        // their copy for the median
  size_t area_next = 0;
  int adapt_countdown = 0;
};

namespace detail {

// The lighting gain, frame over `reference`, as the median ratio of block sums on a sparse grid.
double MedianGain(const cv::Mat& bgr, const cv::Mat& reference8, std::vector<float>* ratios);
// Max over channels of |frame - gain x background| > t, for the pixels [x0, x1) of row y.
void PixelTest(const cv::Mat& bgr, const cv::Mat& background8, float gain, float t, int y, int x0, int x1, cv::Mat* raw);
// Cast shadow at pixel level (darker by a bounded ratio, same chromaticity): clears the shadow
// pixels of row y in [x0, x1) of `raw`, marks them in `shadowed` when given, returns how many.
long ShadowPixels(const cv::Mat& bgr, const cv::Mat& background8, float gain, const ShadowOptions& so, int y, int x0, int x1,
                  cv::Mat* raw, cv::Mat* shadowed);
// Mat::setTo allocates on every call; this does not.
void ClearMat(cv::Mat* m);

// kWht's decision: `raw` (CV_8UC1, the frame's size) person or not before the clean-up.
void WhtDecide(const cv::Mat& bgr, const SegmentOptions& options, float gain, cv::Mat* shadowed, Segmenter::State* s,
               cv::Mat* raw, FrameReport* report);

// kGauss (gauss.cc): the model's extra state for a new background (the expected deviation at
// the plate's edges), the decision, the sum of a row span's evidence in deviations (the clean-up's
// hole test), the silhouette remembered for the next frame's prior, and the deviation's slow
// adaptation where `near` (the person and the shadow, grown) is clear, after the mean's.
void GaussReset(const GaussOptions& options, Segmenter::State* s);
void GaussDecide(const cv::Mat& bgr, const SegmentOptions& options, float gain, cv::Mat* shadowed, Segmenter::State* s,
                 cv::Mat* raw, FrameReport* report);
double GaussEvidenceSum(const Segmenter::State& s, int y, int x0, int x1);
void GaussRemember(const cv::Mat& mask, const GaussOptions& options, Segmenter::State* s);
void GaussAdapt(const cv::Mat& bgr, const cv::Mat& near, const GaussOptions& options, float gain, float rate, Segmenter::State* s);

}  // namespace detail
}  // namespace geomocap::segment
