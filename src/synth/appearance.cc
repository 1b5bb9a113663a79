#include "geomocap/synth/appearance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geomocap/synth/noise.h"

namespace geomocap::synth {
namespace {

// Seed streams, distinct from the noise models' (0..3).
constexpr int kRoomStream = 100;
constexpr int kSensorStream = 101;

int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

uint8_t Channel(double v) { return cv::saturate_cast<uint8_t>(v); }

// Strong clothing colours (BGR) that stand apart from the muted room.
constexpr uint8_t kClothing[][3] = {
    {40, 40, 190}, {190, 70, 30}, {40, 150, 40}, {20, 170, 210}, {150, 40, 150},
    {160, 150, 20}, {30, 90, 200}, {110, 30, 60}, {60, 60, 60},  {200, 120, 90},
};

}  // namespace

bool AppearanceOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!std::isfinite(wall_floor_y)) return fail("wall_floor_y must be finite");
  if (floor_tile_px < 2) return fail("floor_tile_px must be >= 2");
  if (wall_texture_px < 1) return fail("wall_texture_px must be >= 1");
  if (!std::isfinite(upper_lower_split_y)) return fail("upper_lower_split_y must be finite");
  if (pattern_period_px < 2) return fail("pattern_period_px must be >= 2");
  if (!(noise_sigma >= 0 && noise_sigma <= 100)) return fail("noise_sigma must be in [0, 100]");
  if (!(drift_amplitude >= 0 && drift_amplitude < 1)) return fail("drift_amplitude must be in [0, 1)");
  if (!(drift_period_frames > 0) || !std::isfinite(drift_period_frames)) return fail("drift_period_frames must be > 0");
  return true;
}

StatusOr<AppearanceRenderer> AppearanceRenderer::Create(cv::Size size, const AppearanceOptions& options,
                                                        uint64_t seed) {
  std::string error;
  if (!options.IsValid(&error)) return InvalidArgumentError("appearance options: " + error);
  if (size.width <= 0 || size.height <= 0) return InvalidArgumentError("appearance: empty frame size");
  AppearanceRenderer r;
  r.options_ = options;
  r.seed_ = seed;
  cv::RNG rng(NoiseSeed(seed, 0, kRoomStream));
  r.phase_ = rng.uniform(0.0, 2 * std::numbers::pi);

  // A shuffled colour list, so that neighbouring labels (shirt 1, trousers 2) never share a colour.
  constexpr int kColours = static_cast<int>(std::size(kClothing));
  int order[kColours];
  for (int i = 0; i < kColours; ++i) order[i] = i;
  for (int i = kColours - 1; i > 0; --i) std::swap(order[i], order[rng.uniform(0, i + 1)]);
  for (int label = 0; label < 16; ++label) {
    auto& pair = r.palette_[label];
    const auto& c = kClothing[order[label % kColours]];
    const double shade = rng.uniform(0.45, 0.65);  // the pattern's second colour: a darker shade
    for (int k = 0; k < 3; ++k) {
      pair[0][k] = c[k];
      pair[1][k] = Channel(c[k] * shade);
    }
  }

  // The wall: a muted base colour mottled by bilinearly interpolated random cell values.
  const int w = size.width, h = size.height;
  const int wall_floor = options.wall_floor_y < 0 ? static_cast<int>(0.6 * h)
                                                  : std::clamp(static_cast<int>(options.wall_floor_y), 0, h);
  const cv::Vec3d wall(rng.uniform(150.0, 180.0), rng.uniform(165.0, 190.0), rng.uniform(175.0, 200.0));
  const cv::Vec3d tile_a(rng.uniform(80.0, 100.0), rng.uniform(90.0, 110.0), rng.uniform(100.0, 120.0));
  const cv::Vec3d tile_b = tile_a * rng.uniform(1.25, 1.45);
  const int cell = options.wall_texture_px;
  const int cells_x = w / cell + 2, cells_y = h / cell + 2;
  cv::Mat lattice(cells_y, cells_x, CV_64FC1);
  for (int j = 0; j < cells_y; ++j)
    for (int i = 0; i < cells_x; ++i) lattice.at<double>(j, i) = rng.uniform(-18.0, 18.0);
  r.background_.create(size, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    cv::Vec3b* row = r.background_.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      cv::Vec3d c;
      if (y < wall_floor) {
        const double fx = static_cast<double>(x) / cell, fy = static_cast<double>(y) / cell;
        const int i = static_cast<int>(fx), j = static_cast<int>(fy);
        const double ax = fx - i, ay = fy - j;
        const double v = (1 - ay) * ((1 - ax) * lattice.at<double>(j, i) + ax * lattice.at<double>(j, i + 1)) +
                         ay * ((1 - ax) * lattice.at<double>(j + 1, i) + ax * lattice.at<double>(j + 1, i + 1));
        c = wall + cv::Vec3d(v, v, v);
      } else {
        // Tiles on a floor plane seen in perspective: the virtual horizon lies as far above the
        // wall line as the bottom row lies below it, so tiles shrink toward the wall.
        const double span = std::max(1, h - wall_floor);
        const double depth = 2 * span / (y - wall_floor + span);  // 1 at the bottom, 2 at the wall
        const int ti = static_cast<int>(std::floor((x - 0.5 * w) * depth / options.floor_tile_px));
        const int tj = static_cast<int>(std::floor(depth * span / options.floor_tile_px));
        c = ((ti + tj) & 1) != 0 ? tile_a : tile_b;
      }
      row[x] = cv::Vec3b(Channel(c[0]), Channel(c[1]), Channel(c[2]));
    }
  }
  return r;
}

double AppearanceRenderer::Gain(int64_t frame) const {
  return 1 + options_.drift_amplitude *
                 std::sin(2 * std::numbers::pi * static_cast<double>(frame) / options_.drift_period_frames + phase_);
}

Status AppearanceRenderer::Render(const cv::Mat& mask, const cv::Mat* parts, int64_t frame, cv::Mat* bgr) const {
  if (bgr == nullptr) return InvalidArgumentError("appearance: no output frame given");
  if (mask.size() != background_.size() || mask.type() != CV_8UC1) {
    return InvalidArgumentError("appearance: the mask must be CV_8UC1 of the renderer's frame size");
  }
  if (parts != nullptr && (parts->size() != mask.size() || parts->type() != CV_8UC1)) {
    return InvalidArgumentError("appearance: the part image must be CV_8UC1 of the mask's size");
  }
  // The silhouette's centroid anchors the clothing patterns and is the default waist line.
  double n = 0, sx = 0, sy = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] == 0) continue;
      n += 1;
      sx += x;
      sy += y;
    }
  }
  const int ax = n > 0 ? static_cast<int>(std::lround(sx / n)) : 0;
  const int ay = n > 0 ? static_cast<int>(std::lround(sy / n)) : 0;
  const double split = options_.upper_lower_split_y >= 0 ? options_.upper_lower_split_y : ay;
  const int half = std::max(1, options_.pattern_period_px / 2);

  const double gain = Gain(frame);
  const double sigma = options_.noise_sigma;
  cv::RNG rng(NoiseSeed(seed_, frame, kSensorStream));
  bgr->create(mask.size(), CV_8UC3);
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    const uint8_t* p = parts != nullptr ? parts->ptr<uint8_t>(y) : nullptr;
    const cv::Vec3b* back = background_.ptr<cv::Vec3b>(y);
    cv::Vec3b* out = bgr->ptr<cv::Vec3b>(y);
    for (int x = 0; x < mask.cols; ++x) {
      cv::Vec3b c = back[x];
      if (m[x] != 0) {
        const int label = p != nullptr ? p[x] : (y < split ? 1 : 2);
        const int u = FloorDiv(x - ax, half), v = FloorDiv(y - ay, half);
        int bit = 0;
        switch (label % 3) {
          case 0: bit = v & 1; break;        // horizontal stripes
          case 1: bit = (u + v) & 1; break;  // checks
          default: bit = FloorDiv(x - ax + y - ay, half) & 1; break;  // diagonal stripes
        }
        c = palette_[label % 16][bit];
      }
      for (int k = 0; k < 3; ++k) {
        const double noise = sigma > 0 ? rng.gaussian(sigma) : 0.0;
        out[x][k] = Channel(c[k] * gain + noise);
      }
    }
  }
  return Status::Ok();
}

}  // namespace geomocap::synth
