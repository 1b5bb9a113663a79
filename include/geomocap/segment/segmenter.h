// Silhouette segmentation from colour frames against a static background (thesis 1.5.1, 2.2).
//
//   background model  a plate of the empty scene, or the per-pixel median of the first frames
//                     (a moving person does not stay on one pixel for half of them)
//   decision          kGauss: a Gaussian per pixel, as Pfinder [Wren et al. 1997],
//                     the model the thesis's segmentation is compared with: the mean adapts
//                     where no one is, and so does the deviation, which starts from the sensor
//                     noise measured on every frame plus an excess at the plate's edges (a
//                     camera shaking by a pixel, a codec blurring them). A pixel's evidence is
//                     its colour change and its texture change (luma gradients), in deviations,
//                     over 3x3; pixels far above the noise seed the silhouette, which then grows
//                     through pixels only a little above it (hysteresis: a forearm the colour of
//                     the wall is kept because it is attached to the body), and more easily
//                     where the previous frame had the person (temporal coherence).
//                     kWht: 4x4 Walsh-Hadamard transform of every block of frame and background
//                     (per channel); a block is foreground when its coefficients changed by more
//                     than a threshold (thesis Fig. 2.2, [Marichal et al. 2003]); then the
//                     pixels of blocks on the silhouette's border are decided one by one, so the
//                     outline is not a 4x4 staircase. kNaive: per-pixel difference (the thesis's
//                     "navigation" sequence). kMog2, kKnn: OpenCV's adaptive mixtures.
//   lighting          a global gain (the median ratio of block means, frame to background)
//                     compensates uniform changes (kMog2, kKnn see the frame divided by it);
//                     background pixels adapt slowly (rate per frame) so that gradual changes
//                     are absorbed, never where the person is
//   shadows           darker than the background by a bounded ratio, with its colour and (kWht,
//                     kGauss) its texture: cast shadow, not person (kMog2, kKnn: their own
//                     shadow label); kGauss grows the shadow from such pixels into its penumbra
//                     and keeps it as shadow when its rim fades out, or when, on a textured
//                     floor, its darkening varies far less than the floor (a hard edge)
//   clean-up          open, close, fill holes below a size (a hole between an arm and the body
//                     is real and stays; kGauss also fills a larger one whose pixels changed
//                     clearly: the camouflaged middle of a limb), keep the largest blob and the
//                     blobs within a narrow gap of it (a hand cut off at the wrist); a per-frame
//                     report says whether the person is missing, cut by the image border, or
//                     merged with something, and how many blobs were joined
#pragma once

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"

namespace geomocap::segment {

enum class Method { kGauss, kWht, kNaive, kMog2, kKnn };
std::string_view MethodName(Method m);
bool ParseMethod(std::string_view name, Method* out);

struct WhtOptions {
  // Per channel, the summed absolute change of the block's 16 coefficients (Wht4x4, the DC one
  // weighted by dc_weight) divided by 4, in grey levels: a uniform change of d grey levels
  // scores dc_weight x d. Sensor noise of sigma 2 alone scores about 6; 16-20 scored best on
  // bench/segmentation (docs/ACCURACY.md), 9 let noise through, 26 lost dark limbs.
  double block_threshold = 16.0;
  // Weight of the DC coefficient (the block's mean brightness) against the 15 AC ones: below 1,
  // texture and edges count more than brightness, which lighting changes most.
  double dc_weight = 0.5;
  // Border refinement: a pixel of a border block is person when some channel differs from the
  // (gain-compensated) background by more than this many grey levels.
  double pixel_threshold = 28.0;
};

// kGauss. Thresholds are in deviations of the per-pixel model: sqrt(noise^2 + excess^2), the
// noise measured on each frame (the median change of background pixels), the excess learnt per
// pixel (starting at the plate's edges).
struct GaussOptions {
  // Seeds: a pixel this far above the noise (3x3 mean of its evidence) is person. Sensor noise
  // alone reaches 4 deviations at about one pixel in 10^4 after the 3x3 mean.
  double seed_sigmas = 7.0;
  // Growth: a pixel connected to a seed through pixels at least this far above the noise is
  // person too; within prior_radius_px of the previous frame's silhouette, prior_sigmas.
  double grow_sigmas = 3.2;
  double prior_sigmas = 2.5;
  int prior_radius_px = 4;
  // Texture: the luma gradient's change counts this much against the colour change (both in
  // grey levels): it finds a plain limb over a textured wall and a patterned one over a plain wall.
  double texture_weight = 0.7;
  // Sensor noise floor (grey levels): a lossless, noise-free video still gets this deviation.
  double min_noise = 1.0;
  // Colour changes are measured from the model's value widened toward its 3x3 range (per
  // channel, min to max) by this share: a camera that moved by a pixel or a codec that blurred an
  // edge lands inside the range; the whole range (1) would also hide a garment of the floor's
  // colour across a tile joint.
  double shake_tolerance = 0.5;
  // The deviation at an edge starts at this share of the model's 3x3 range (a codec's ringing,
  // the other half of a shake) and adapts.
  double edge_spread = 0.15;
  // An enclosed hole larger than the clean-up's hole size is filled when the mean evidence of
  // its pixels is above this (the camouflaged middle of a limb: between arm and body, the
  // background behind is unchanged and scores the noise, about 1).
  double hole_sigmas = 2.0;
  // A shadow keeps the floor's texture: at a shadow seed the frame's luma gradient is the
  // model's times the darkening ratio, within this many deviations of the gradients' noise.
  double shadow_texture_sigmas = 3.0;
  // Where the model is plain, shadows are sought only in this bottom share of the last
  // silhouette's height (and below it): a cast shadow lies on the floor about the feet, while
  // shading makes a plain garment of the wall's colour look like one anywhere.
  double shadow_band = 0.12;
  // ... darker than max (a plain garment shaded toward its edges darkens less) and lighter than
  // min: dark shoes over a plain grey floor keep its chromaticity at ratios of 0.35-0.45
  // (bench/segmentation_hard dodge: both feet lost in every frame at no minimum), while a cast
  // shadow under room light darkens the floor to about 0.5-0.8. A darker shadow on a plain
  // floor stays with the person: a longer foot, rather than no foot.
  double shadow_plain_min_ratio = 0.5;
  double shadow_plain_max_ratio = 0.8;

  bool IsValid(std::string* error) const;
};

struct ShadowOptions {
  bool enabled = true;
  // Darker than the background by a ratio in [min_ratio, max_ratio] ...
  double min_ratio = 0.35;
  double max_ratio = 0.92;
  // ... kWht: a block whose three channels darken by ratios within max_ratio_spread of each
  // other and whose texture (AC coefficients) is the background's scaled by them is shadow;
  double max_ratio_spread = 0.08;
  // kNaive, and kWht at a shadow's edge: a pixel whose chromaticity (BGR / sum) differs by at
  // most this much is shadow.
  double max_chroma_change = 0.035;
};

struct CleanupOptions {
  int open_radius_px = 1;         // removes specks up to about 2 px wide; 0 = off
  // Bridges cracks up to about 2 px wide; 0 = off. 2 (cracks to 4 px) joined a hand raised
  // beside the head to it across a 3 px gap (bench/segmentation wave: track error 4.8 % against
  // 1.0 %).
  int close_radius_px = 1;
  // Holes smaller than this fraction of the blob's bounding-box area are filled; larger ones
  // (between an arm and the body) stay.
  double max_hole_fraction = 0.004;
  bool keep_largest = true;
  // With keep_largest: other blobs of at least join_min_area of the largest's area whose gap to
  // it is at most join_gap of its height are kept too (a hand cut off at the wrist by a
  // camouflaged band; 0 = off).
  double join_gap = 0.04;
  double join_min_area = 0.002;
  // ... and blobs of at least join_large_area of its area within join_large_gap of its height
  // (half the body cut off at the waist by a shirt stripe of the wall's colour:
  // bench/segmentation_hard grey dodge, the upper body dropped in two thirds of the frames).
  double join_large_area = 0.15;
  double join_large_gap = 0.1;
  // Report thresholds.
  double min_area_fraction = 0.002;  // of the image: below, the person is missing
  double merge_factor = 1.6;         // area above this times the recent median: merged
};

struct SegmentOptions {
  // kGauss: on bench/segmentation_hard (20 views of camouflage, drift, shadows, codecs, shake)
  // 93 % of the visible tips inside the mask and mean IoU 0.935, against kWht's 41 % and 0.684
  // (docs/ACCURACY.md).
  Method method = Method::kGauss;
  int background_frames = 25;     // frames whose median is the background when no plate is given
  double adapt_rate = 0.02;       // per frame, background pixels only (kGauss, kWht, kNaive); 0 = static
  bool compensate_gain = true;    // global lighting gain
  double naive_threshold = 30.0;  // kNaive: grey levels, largest channel difference
  // kMog2, kKnn: per frame after training (1 / history 2000). Both call a mode background once
  // it holds 10 % of the weight, so at 0.002 a person who stays put dissolved within about 50
  // frames (bench/segmentation: IoU 0.37 on the wheelchair); lighting drift is the gain's job.
  double model_learning_rate = 0.0005;
  // kMog2, kKnn trained on a plate: the sensor noise (grey levels) of the copies they learn
  // from, as one noise-free image has no spread to learn.
  double plate_noise_sigma = 2.5;
  GaussOptions gauss;
  WhtOptions wht;
  ShadowOptions shadow;
  CleanupOptions cleanup;

  bool IsValid(std::string* error) const;
};

struct FrameReport {
  int frame = -1;
  long area = 0;                  // pixels of the kept blob
  cv::Rect box;                   // its bounding box
  bool missing = false;           // no blob, or one below min_area_fraction
  bool cut_by_border = false;     // the blob touches the image border
  bool merged = false;            // the blob grew past merge_factor x the recent median area
  long dropped_blobs = 0;         // other blobs removed by keep_largest
  long joined_blobs = 0;          // other blobs kept for being near the largest (CleanupOptions::join_gap)
  double noise_sigma = 0;         // kGauss: the sensor noise measured, grey levels
  double gain = 1;                // lighting gain measured
  long shadow_pixels = 0;         // foreground pixels relabelled as shadow
  cv::Rect decided;               // kGauss: the region decided pixel by pixel; the rest of the
                                  // frame was background at a sparse look (empty: all of it was)
};

// One sequence at a time: frames in order, all of one size. Owns its buffers.
class Segmenter {
 public:
  explicit Segmenter(const SegmentOptions& options);
  ~Segmenter();
  Segmenter(Segmenter&&) noexcept;
  Segmenter& operator=(Segmenter&&) noexcept;

  Status Validate() const;

  // The background: a plate of the empty scene (CV_8UC3), or the median of `frames` (at least
  // one, all CV_8UC3 of one size). kMog2 / kKnn are trained on them instead.
  Status SetBackground(const cv::Mat& plate);
  Status LearnBackground(const std::vector<cv::Mat>& frames);
  bool has_background() const;
  const cv::Mat& background() const;  // CV_8UC3, the current (adapted) model; kWht, kNaive

  // `bgr` CV_8UC3 of the background's size; `mask` CV_8UC1, 255 = person. Errors: no
  // background yet, another size or type (naming the frame).
  Status Apply(const cv::Mat& bgr, int frame, cv::Mat* mask, FrameReport* report);

 public:
  struct State;  // the model and the buffers (segmenter.cc)

 private:
  SegmentOptions options_;
  std::unique_ptr<State> state_;
};

// The 4x4 Walsh-Hadamard transform of a block (row-major in and out), scaled by 1/4 so that
// out[0] is 4 x the block mean: out = H in H^T / 4 with H the natural-order Hadamard matrix
// [[1,1,1,1],[1,-1,1,-1],[1,1,-1,-1],[1,-1,-1,1]]. Exposed for tests.
void Wht4x4(const std::array<float, 16>& in, std::array<float, 16>* out);

// kWht's decision variable for every whole 4x4 block (CV_32FC1, rows x cols = image / 4): per
// channel, the sum over the 16 coefficients of |Wht4x4(frame) - gain x Wht4x4(background)|
// (the DC one weighted by dc_weight) divided by 4, averaged over the three channels: the score
// WhtOptions::block_threshold is compared with. Exposed for tests and tuning.
Status WhtBlockScores(const cv::Mat& bgr, const cv::Mat& background, double gain, double dc_weight, cv::Mat* scores);

// Intersection over union of two masks (non-zero = person); 1 when both are empty.
double MaskIoU(const cv::Mat& a, const cv::Mat& b);
// Boundary F-score (DAVIS-style): precision and recall of the two outlines within `tolerance_px`.
double BoundaryFScore(const cv::Mat& a, const cv::Mat& truth, double tolerance_px = 2.0);

}  // namespace geomocap::segment
