// RGB frames for a synthetic sequence: the silhouette dressed in textured clothing over a
// textured static room, with sensor noise and a slow lighting drift.
//
// The segmentation stage (thesis 2.2) works on colour frames against a learned background;
// these frames give it the difficulties of a real studio in a controlled, exactly repeatable
// form: texture on both the person and the background (so block statistics are not trivially
// separable), per-frame sensor noise, and a global gain that drifts over time (the reason a
// background model has to adapt). Everything depends only on the seed and the frame index.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"

namespace geomocap::synth {

struct AppearanceOptions {
  // The room: a plastered wall above a tiled floor.
  double wall_floor_y = -1;     // image pixels, y down: where the wall meets the floor; < 0 = 0.6 * height
  int floor_tile_px = 32;       // image pixels: width of a floor tile at the bottom row, >= 2
  int wall_texture_px = 12;     // image pixels: cell size of the wall's mottled texture, >= 1

  // The clothing: a procedural pattern (stripes, checks or diagonal stripes with two colours)
  // per clothing label, anchored at the silhouette's centroid so that it moves with the body.
  // Without a part image, rows above `upper_lower_split_y` wear label 1 (shirt) and the others
  // label 2 (trousers).
  double upper_lower_split_y = -1;  // image pixels, y down; < 0 = the silhouette's centroid row
  int pattern_period_px = 8;        // image pixels: period of the clothing patterns, >= 2

  // The sensor and the light.
  double noise_sigma = 2.0;           // grey levels (0..255), per channel, Gaussian; 0 = none
  double drift_amplitude = 0.08;      // relative: gain = 1 + amplitude * sin(2 pi frame / period + phase)
  double drift_period_frames = 300;   // frames, > 0; the phase is drawn from the seed

  // False with a message naming the field when a value is out of range.
  bool IsValid(std::string* error) const;
};

// Renders frames of one sequence. Create() builds the static room once; Render() is then
// allocation-free once `bgr` has the frame size.
class AppearanceRenderer {
 public:
  // Errors: invalid options, an empty size.
  static StatusOr<AppearanceRenderer> Create(cv::Size size, const AppearanceOptions& options, uint64_t seed);

  // Frame `frame` (>= 0) of the sequence into `bgr` (CV_8UC3, reused through create()).
  // `mask`: CV_8UC1 of the frame size, non-zero = person. `parts` (optional): CV_8UC1 of the
  // frame size, a clothing label per person pixel (any value; each value gets its own pattern,
  // for instance the region bits of docs/GROUND_TRUTH.md or a body-part index).
  // Errors: size or type mismatches, a null `bgr`.
  Status Render(const cv::Mat& mask, const cv::Mat* parts, int64_t frame, cv::Mat* bgr) const;

  // The lighting gain of a frame (1 = the room as built).
  double Gain(int64_t frame) const;

  // The room as built (BGR, CV_8UC3), before lighting and sensor noise.
  const cv::Mat& background() const { return background_; }

 private:
  AppearanceRenderer() = default;
  AppearanceOptions options_;
  uint64_t seed_ = 0;
  double phase_ = 0;          // radians
  cv::Mat background_;
  cv::Vec3b palette_[16][2];  // two colours per clothing label (label % 16)
};

}  // namespace geomocap::synth
