// Segmentation noise: turning a perfect synthetic silhouette into one that looks like the output
// of a real segmenter.
//
// The thesis's real-world sequences fail in a few recognisable ways (chapter 2.2 and the
// discussion of real conditions): the cast shadow under the feet is segmented as person (the
// main real-world error), Walsh-Hadamard segmentation decides per 4x4 block so borders are
// staircases, isolated background specks and holes in the body come from texture and sensor
// noise, and a limb whose colour matches the background is partly lost. Each model here
// reproduces one of them on a CV_8UC1 mask (255 = person) so that every pipeline stage can be
// scored against the clean mask under the same errors.
//
// Every model has a `strength` in [0, 1]: 0 leaves the mask exactly as it is, 1 is the
// strongest version documented on the field. Randomness comes from a 64-bit seed only (OpenCV's
// cv::RNG, which is the same on every platform), so a (seed, frame) pair always gives the same
// mask. The models work in place on the output with no scratch buffers: ApplyNoise allocates
// nothing once `out` has the mask's size and type, hence no Context object.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"

namespace geomocap::synth {

// (a) The shadow cast on the floor under the feet, merged into the silhouette.
//
// Seen from a camera slightly above the floor, a shadow is a flat dark blob that touches the
// soles and spreads along the floor. It is drawn as the lower half of an ellipse whose top edge
// lies on the floor line and spans the feet plus `strength * reach_px` on either side (shared
// between the sides by `light_side`), reaching `strength * depth_px` below the floor line. Only
// pixels at or below the floor line (y >= floor_y) are ever added. The reach and the depth are
// jittered per seed by up to +-`jitter` (relative) so that shadows differ between frames.
struct ShadowOptions {
  double strength = 0;     // [0, 1]; 0 = no shadow
  double reach_px = 40;    // image pixels: extent beyond the outermost feet at strength 1
  double depth_px = 10;    // image pixels: how far below the floor line it reaches at strength 1
  double light_side = 0.3; // [-1, 1]: share of the reach thrown to the image's right (+) or left (-)
  double jitter = 0.2;     // [0, 1): relative random variation of reach and depth
  // Feet more than this above the floor line (image pixels) are in the air and cast no attached
  // shadow; when no foot touches the floor there is no shadow.
  double max_foot_height_px = 6;
};

// (b) Block-quantised borders, as Walsh-Hadamard segmentation produces (thesis 2.2).
//
// The image is cut into `block_size` x `block_size` blocks aligned to the top-left corner
// (partial blocks at the right and bottom edges count as blocks). A mixed block (some person,
// some background pixels) is set wholly to person when at least `fill_threshold` of its pixels
// are person, else wholly to background. With strength 1 every mixed block is decided this way,
// so every block of the result is uniform; with strength s each mixed block is decided with
// probability s (random per seed), the others keep their pixels.
struct BlockOptions {
  double strength = 0;          // [0, 1]; share of the mixed blocks that are quantised
  int block_size = 4;           // image pixels, >= 1; 4 as in the thesis's WH segmentation
  double fill_threshold = 0.5;  // (0, 1]: share of person pixels that makes a block person
};

// (c) Speckle and holes: false foreground specks in the background and false background holes
// inside the body, both small discs of radius 1..`max_radius_px`.
//
// A speck is placed only where the disc and a one-pixel ring around it are background, so
// every speck is a new connected component; a hole only where the disc and a one-pixel ring
// around it are person, so every hole is enclosed by the body. Positions are drawn at random
// (holes within the body's bounding box); after `max_attempts` failed draws per disc the disc
// is skipped, so a body too thin for a hole gets none.
struct SpeckleOptions {
  double strength = 0;        // [0, 1]; scales the counts below
  int specks_at_full = 30;    // specks per frame at strength 1
  int holes_at_full = 8;      // holes per frame at strength 1
  int max_radius_px = 2;      // image pixels, >= 0 (0 = single pixels)
  int max_attempts = 50;      // random draws per disc before giving up
};

// (d) A missing limb fragment: a band across a region (say a forearm) removed from the mask.
//
// The region's main axis comes from its second-order moments; the region's pixels whose
// projection on that axis falls in a window of `strength` times the region's extent along the
// axis are removed (set to 0), the window placed at random along the axis. Only pixels of the
// region are ever removed; strength 1 removes the whole region.
struct FragmentOptions {
  double strength = 0;  // [0, 1]; share of the region's length removed
};

// The per-frame scene facts that some models need, in image pixels (origin top-left, y down).
struct NoiseScene {
  std::span<const cv::Point2d> feet;       // where each sole meets the floor (shadow)
  double floor_y = -1;                     // the floor line under the feet; < 0 = no shadow
  const cv::Mat* fragment_region = nullptr;  // CV_8UC1, non-zero = region to cut; null = none
};

// All models; applied in the order fragment, shadow, blocks, speckle (what is lost or added in
// the scene first, then the segmenter's block decision, then pixel noise on top, so that specks
// and holes stay visible even with block quantisation on).
struct NoiseOptions {
  ShadowOptions shadow;
  BlockOptions blocks;
  SpeckleOptions speckle;
  FragmentOptions fragment;

  // False with a message naming the field when a value is out of range.
  bool IsValid(std::string* error) const;
  // True when every strength is 0 (ApplyNoise then copies the mask).
  bool IsIdentity() const;
};

// The shadow's outline for one frame, image pixels: columns from `left` to `right` (continuous;
// AddCastShadow fills the whole pixels between them), each reaching depth * sqrt(1 - t^2) rows
// below the floor line, t = (x - centre) / half. `present` is false when no foot touches the
// floor (or strength is 0): then nothing is drawn. The colour frames' shadow (appearance.h)
// uses the same outline, so the mask noise and the picture agree for the same seed.
struct CastShadowGeometry {
  bool present = false;
  double left = 0, right = 0;   // pixels
  double centre = 0, half = 0.5;  // pixels
  double floor_y = -1;          // pixels: the top edge
  double depth = 0;             // pixels below the floor line at the centre
};
CastShadowGeometry ComputeCastShadow(const ShadowOptions& options, std::span<const cv::Point2d> feet, double floor_y,
                                     uint64_t seed);

// The individual models, in place on `mask` (CV_8UC1, 255 = person). `seed` fully determines
// the random choices. Contract: a non-null, non-empty CV_8UC1 mask and valid options (asserts).
void AddCastShadow(const ShadowOptions& options, std::span<const cv::Point2d> feet, double floor_y,
                   uint64_t seed, cv::Mat* mask);
void QuantiseBlocks(const BlockOptions& options, uint64_t seed, cv::Mat* mask);
void AddSpeckleAndHoles(const SpeckleOptions& options, uint64_t seed, cv::Mat* mask);
// `region` must have the mask's size.
void RemoveFragment(const FragmentOptions& options, const cv::Mat& region, uint64_t seed, cv::Mat* mask);

// The seed of one model for one frame: a hash of (seed, frame, model index), so that frames
// and models draw independent random numbers and a frame can be re-rendered on its own.
uint64_t NoiseSeed(uint64_t seed, int64_t frame, int model);

// Copies `mask` (CV_8UC1, non-zero = person) into `out` (reused through create(); may be the
// same Mat as `mask`) as a 0/255 mask and applies every model. Errors: invalid options, an
// empty or non-CV_8UC1 mask, a fragment region of another size or type, a null `out`.
Status ApplyNoise(const cv::Mat& mask, const NoiseScene& scene, const NoiseOptions& options,
                  uint64_t seed, int64_t frame, cv::Mat* out);

}  // namespace geomocap::synth
