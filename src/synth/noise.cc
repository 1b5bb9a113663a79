#include "geomocap/synth/noise.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace geomocap::synth {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

bool InUnit(double v) { return std::isfinite(v) && v >= 0 && v <= 1; }

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

// True when every pixel of the square of half-size `half` around (cx, cy) equals `value`
// (0 or non-zero); pixels outside the image count as `outside_matches`.
bool SquareIs(const cv::Mat& mask, int cx, int cy, int half, bool person, bool outside_matches) {
  for (int y = cy - half; y <= cy + half; ++y) {
    for (int x = cx - half; x <= cx + half; ++x) {
      if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows) {
        if (!outside_matches) return false;
        continue;
      }
      if ((mask.at<uint8_t>(y, x) != 0) != person) return false;
    }
  }
  return true;
}

// A disc of radius r: dx^2 + dy^2 <= r^2 + r (r = 0 is one pixel, r = 1 a 3x3 square).
void FillDisc(cv::Mat* mask, int cx, int cy, int r, uint8_t value) {
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r + r) continue;
      const int x = cx + dx, y = cy + dy;
      if (x >= 0 && y >= 0 && x < mask->cols && y < mask->rows) mask->at<uint8_t>(y, x) = value;
    }
  }
}

}  // namespace

uint64_t NoiseSeed(uint64_t seed, int64_t frame, int model) {
  return SplitMix64(SplitMix64(SplitMix64(seed) ^ static_cast<uint64_t>(frame)) ^ static_cast<uint64_t>(model));
}

bool NoiseOptions::IsValid(std::string* error) const {
  if (!InUnit(shadow.strength)) return Fail(error, "shadow.strength must be in [0, 1]");
  if (!(shadow.reach_px >= 0) || !std::isfinite(shadow.reach_px)) return Fail(error, "shadow.reach_px must be >= 0");
  if (!(shadow.depth_px >= 0) || !std::isfinite(shadow.depth_px)) return Fail(error, "shadow.depth_px must be >= 0");
  if (!(shadow.light_side >= -1 && shadow.light_side <= 1)) return Fail(error, "shadow.light_side must be in [-1, 1]");
  if (!(shadow.jitter >= 0 && shadow.jitter < 1)) return Fail(error, "shadow.jitter must be in [0, 1)");
  if (!(shadow.max_foot_height_px >= 0)) return Fail(error, "shadow.max_foot_height_px must be >= 0");
  if (!InUnit(blocks.strength)) return Fail(error, "blocks.strength must be in [0, 1]");
  if (blocks.block_size < 1 || blocks.block_size > 256) return Fail(error, "blocks.block_size must be in [1, 256]");
  if (!(blocks.fill_threshold > 0 && blocks.fill_threshold <= 1)) return Fail(error, "blocks.fill_threshold must be in (0, 1]");
  if (!InUnit(speckle.strength)) return Fail(error, "speckle.strength must be in [0, 1]");
  if (speckle.specks_at_full < 0) return Fail(error, "speckle.specks_at_full must be >= 0");
  if (speckle.holes_at_full < 0) return Fail(error, "speckle.holes_at_full must be >= 0");
  if (speckle.max_radius_px < 0 || speckle.max_radius_px > 64) return Fail(error, "speckle.max_radius_px must be in [0, 64]");
  if (speckle.max_attempts < 1) return Fail(error, "speckle.max_attempts must be >= 1");
  if (!InUnit(fragment.strength)) return Fail(error, "fragment.strength must be in [0, 1]");
  return true;
}

bool NoiseOptions::IsIdentity() const {
  return shadow.strength == 0 && blocks.strength == 0 && speckle.strength == 0 && fragment.strength == 0;
}

CastShadowGeometry ComputeCastShadow(const ShadowOptions& options, std::span<const cv::Point2d> feet, double floor_y,
                                     uint64_t seed) {
  CastShadowGeometry g;
  if (options.strength <= 0 || floor_y < 0 || feet.empty()) return g;
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  for (const cv::Point2d& f : feet) {
    if (floor_y - f.y > options.max_foot_height_px) continue;  // foot in the air
    x_min = std::min(x_min, f.x);
    x_max = std::max(x_max, f.x);
  }
  if (!(x_min <= x_max)) return g;
  cv::RNG rng(seed);
  const double reach_jitter = 1 + options.jitter * (2 * rng.uniform(0.0, 1.0) - 1);
  const double depth_jitter = 1 + options.jitter * (2 * rng.uniform(0.0, 1.0) - 1);
  const double reach = options.strength * options.reach_px * reach_jitter;
  g.present = true;
  g.depth = options.strength * options.depth_px * depth_jitter;
  g.left = x_min - reach * (1 - options.light_side);
  g.right = x_max + reach * (1 + options.light_side);
  g.centre = 0.5 * (g.left + g.right);
  g.half = std::max(0.5 * (g.right - g.left), 0.5);
  g.floor_y = floor_y;
  return g;
}

void AddCastShadow(const ShadowOptions& options, std::span<const cv::Point2d> feet, double floor_y,
                   uint64_t seed, cv::Mat* mask) {
  assert(mask != nullptr && mask->type() == CV_8UC1);
  const CastShadowGeometry g = ComputeCastShadow(options, feet, floor_y, seed);
  if (!g.present) return;
  const int y0 = static_cast<int>(std::ceil(floor_y));
  const int x_begin = std::max(0, static_cast<int>(std::ceil(g.left)));
  const int x_end = std::min(mask->cols - 1, static_cast<int>(std::floor(g.right)));
  if (y0 >= mask->rows) return;
  for (int x = x_begin; x <= x_end; ++x) {
    const double t = (x - g.centre) / g.half;
    // The top row (the floor line itself) is always covered, so the blob touches the soles.
    const int rows = static_cast<int>(std::lround(g.depth * std::sqrt(std::max(0.0, 1 - t * t))));
    const int y_last = std::min(mask->rows - 1, y0 + rows);
    for (int y = y0; y <= y_last; ++y) mask->at<uint8_t>(y, x) = 255;
  }
}

void QuantiseBlocks(const BlockOptions& options, uint64_t seed, cv::Mat* mask) {
  assert(mask != nullptr && mask->type() == CV_8UC1 && options.block_size >= 1);
  if (options.strength <= 0) return;
  cv::RNG rng(seed);
  const int b = options.block_size;
  for (int by = 0; by < mask->rows; by += b) {
    const int h = std::min(b, mask->rows - by);
    for (int bx = 0; bx < mask->cols; bx += b) {
      const int w = std::min(b, mask->cols - bx);
      int person = 0;
      for (int y = by; y < by + h; ++y) {
        const uint8_t* row = mask->ptr<uint8_t>(y);
        for (int x = bx; x < bx + w; ++x) person += row[x] != 0 ? 1 : 0;
      }
      const int n = w * h;
      if (person == 0 || person == n) continue;
      if (options.strength < 1 && rng.uniform(0.0, 1.0) >= options.strength) continue;
      const uint8_t value = person >= options.fill_threshold * n ? 255 : 0;
      for (int y = by; y < by + h; ++y) {
        uint8_t* row = mask->ptr<uint8_t>(y);
        std::fill(row + bx, row + bx + w, value);
      }
    }
  }
}

void AddSpeckleAndHoles(const SpeckleOptions& options, uint64_t seed, cv::Mat* mask) {
  assert(mask != nullptr && mask->type() == CV_8UC1);
  if (options.strength <= 0 || mask->empty()) return;
  cv::RNG rng(seed);
  const int specks = static_cast<int>(std::lround(options.strength * options.specks_at_full));
  const int holes = static_cast<int>(std::lround(options.strength * options.holes_at_full));
  // Holes are drawn inside the body's bounding box: the body is often a small part of the frame.
  int x0 = mask->cols, y0 = mask->rows, x1 = -1, y1 = -1;
  for (int y = 0; y < mask->rows; ++y) {
    const uint8_t* row = mask->ptr<uint8_t>(y);
    for (int x = 0; x < mask->cols; ++x) {
      if (row[x] == 0) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  for (int k = 0; k < specks + holes; ++k) {
    const bool speck = k < specks;
    if (!speck && x1 < 0) break;  // no body, no holes
    const int r = rng.uniform(0, options.max_radius_px + 1);
    for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
      const int cx = speck ? rng.uniform(0, mask->cols) : rng.uniform(x0, x1 + 1);
      const int cy = speck ? rng.uniform(0, mask->rows) : rng.uniform(y0, y1 + 1);
      // The one-pixel ring (a square of half-size r + 1) keeps a speck apart from everything
      // else and a hole enclosed by the body, in 8-connectivity.
      if (!SquareIs(*mask, cx, cy, r + 1, /*person=*/!speck, /*outside_matches=*/speck)) continue;
      FillDisc(mask, cx, cy, r, speck ? 255 : 0);
      break;
    }
  }
}

void RemoveFragment(const FragmentOptions& options, const cv::Mat& region, uint64_t seed, cv::Mat* mask) {
  assert(mask != nullptr && mask->type() == CV_8UC1 && region.type() == CV_8UC1 && region.size() == mask->size());
  if (options.strength <= 0) return;
  // Centroid and second-order central moments of the region, for its main axis.
  double n = 0, sx = 0, sy = 0;
  for (int y = 0; y < region.rows; ++y) {
    const uint8_t* row = region.ptr<uint8_t>(y);
    for (int x = 0; x < region.cols; ++x) {
      if (row[x] == 0) continue;
      n += 1;
      sx += x;
      sy += y;
    }
  }
  if (n == 0) return;
  const double cx = sx / n, cy = sy / n;
  double mu20 = 0, mu02 = 0, mu11 = 0;
  for (int y = 0; y < region.rows; ++y) {
    const uint8_t* row = region.ptr<uint8_t>(y);
    for (int x = 0; x < region.cols; ++x) {
      if (row[x] == 0) continue;
      mu20 += (x - cx) * (x - cx);
      mu02 += (y - cy) * (y - cy);
      mu11 += (x - cx) * (y - cy);
    }
  }
  const double angle = 0.5 * std::atan2(2 * mu11, mu20 - mu02);
  const double ux = std::cos(angle), uy = std::sin(angle);
  double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
  for (int y = 0; y < region.rows; ++y) {
    const uint8_t* row = region.ptr<uint8_t>(y);
    for (int x = 0; x < region.cols; ++x) {
      if (row[x] == 0) continue;
      const double t = (x - cx) * ux + (y - cy) * uy;
      t_min = std::min(t_min, t);
      t_max = std::max(t_max, t);
    }
  }
  cv::RNG rng(seed);
  const double width = options.strength * (t_max - t_min);
  const double t0 = t_min + rng.uniform(0.0, 1.0) * (t_max - t_min - width);
  const bool all = options.strength >= 1;
  for (int y = 0; y < region.rows; ++y) {
    const uint8_t* row = region.ptr<uint8_t>(y);
    uint8_t* out = mask->ptr<uint8_t>(y);
    for (int x = 0; x < region.cols; ++x) {
      if (row[x] == 0) continue;
      const double t = (x - cx) * ux + (y - cy) * uy;
      if (all || (t >= t0 && t <= t0 + width)) out[x] = 0;
    }
  }
}

Status ApplyNoise(const cv::Mat& mask, const NoiseScene& scene, const NoiseOptions& options,
                  uint64_t seed, int64_t frame, cv::Mat* out) {
  std::string error;
  if (!options.IsValid(&error)) return InvalidArgumentError("noise options: " + error);
  if (out == nullptr) return InvalidArgumentError("noise: no output mask given");
  if (mask.empty() || mask.type() != CV_8UC1) {
    return InvalidArgumentError("noise: the mask must be a non-empty CV_8UC1 image");
  }
  const bool cut = options.fragment.strength > 0 && scene.fragment_region != nullptr;
  if (cut && (scene.fragment_region->size() != mask.size() || scene.fragment_region->type() != CV_8UC1)) {
    return InvalidArgumentError("noise: fragment_region must be CV_8UC1 of the mask's size");
  }
  // A header copy keeps the input alive when `out` is the input itself, and create() is then a
  // no-op; the binarisation below is safe in place.
  const cv::Mat in = mask;
  out->create(in.size(), CV_8UC1);
  for (int y = 0; y < in.rows; ++y) {
    const uint8_t* src = in.ptr<uint8_t>(y);
    uint8_t* dst = out->ptr<uint8_t>(y);
    for (int x = 0; x < in.cols; ++x) dst[x] = src[x] != 0 ? 255 : 0;
  }
  if (cut) RemoveFragment(options.fragment, *scene.fragment_region, NoiseSeed(seed, frame, 3), out);
  AddCastShadow(options.shadow, scene.feet, scene.floor_y, NoiseSeed(seed, frame, 0), out);
  QuantiseBlocks(options.blocks, NoiseSeed(seed, frame, 1), out);
  AddSpeckleAndHoles(options.speckle, NoiseSeed(seed, frame, 2), out);
  return Status::Ok();
}

}  // namespace geomocap::synth
