#include "geomocap/synth/appearance.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "geomocap/synth/body.h"
#include "geomocap/synth/noise.h"

namespace geomocap::synth {
namespace {

// Seed streams, distinct from the noise models' (0..3).
constexpr int kRoomStream = 100;
constexpr int kSensorStream = 101;
constexpr int kDressStream = 102;
constexpr int kDecorStream = 103;
constexpr int kShakeStream = 104;
constexpr int kLightStream = 105;

// Materials of the dressed person.
constexpr int kSkin = 0, kShirt = 1, kTrousers = 2, kShoes = 3, kHair = 4;

int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

uint8_t Channel(double v) { return cv::saturate_cast<uint8_t>(v); }

// A value in [0, 1) from integer coordinates: per-tile and per-plank variation of the floors.
double Hash01(uint64_t seed, int i, int j) {
  const uint64_t h = NoiseSeed(seed, (static_cast<int64_t>(i) << 32) ^ static_cast<uint32_t>(j), kRoomStream);
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

cv::Vec3b Rgb(int r, int g, int b) { return cv::Vec3b(static_cast<uint8_t>(b), static_cast<uint8_t>(g), static_cast<uint8_t>(r)); }

// Strong clothing colours (BGR) that stand apart from the muted room.
constexpr uint8_t kClothing[][3] = {
    {40, 40, 190}, {190, 70, 30}, {40, 150, 40}, {20, 170, 210}, {150, 40, 150},
    {160, 150, 20}, {30, 90, 200}, {110, 30, 60}, {60, 60, 60},  {200, 120, 90},
};

struct NamedColour {
  const char* name;
  int r, g, b;
};
// Colours by name (RGB, as people quote them). The first groups are what "auto" garments draw
// from; the skin tones are the SkinTone presets.
constexpr NamedColour kColours[] = {
    {"red", 180, 40, 40},       {"navy", 40, 50, 100},    {"green", 50, 120, 60},     {"mustard", 200, 160, 40},
    {"white", 235, 235, 230},   {"grey", 140, 140, 140},  {"plum", 110, 50, 90},      {"sky_blue", 120, 170, 220},
    {"denim", 60, 85, 130},     {"black", 35, 35, 38},    {"khaki", 170, 150, 110},   {"dark_grey", 80, 80, 84},
    {"beige", 215, 195, 160},   {"brown", 100, 70, 50},   {"light_grey", 200, 200, 196}, {"cream", 238, 228, 205},
    {"blue", 50, 90, 170},      {"yellow", 220, 200, 60}, {"pink", 230, 170, 180},    {"orange", 220, 120, 40},
    {"skin_light", 234, 196, 170}, {"skin_medium", 206, 160, 124}, {"skin_tan", 180, 132, 96},
    {"skin_brown", 134, 92, 64},   {"skin_dark", 88, 60, 44},
    {"hair_black", 28, 24, 22},    {"hair_brown", 70, 45, 28},  {"hair_auburn", 120, 60, 35},
    {"hair_blond", 200, 170, 110}, {"hair_grey", 165, 162, 158},
};
constexpr const char* kShirtColours[] = {"red", "navy", "green", "mustard", "white", "grey", "plum", "sky_blue", "pink", "cream"};
constexpr const char* kTrouserColours[] = {"denim", "black", "khaki", "dark_grey", "beige", "brown", "grey"};
constexpr const char* kShoeColours[] = {"black", "brown", "white", "dark_grey"};
constexpr const char* kHairColours[] = {"hair_black", "hair_black", "hair_brown", "hair_brown", "hair_auburn", "hair_blond",
                                        "hair_grey"};

cv::Vec3b Named(const char* name) {
  for (const NamedColour& c : kColours)
    if (std::string(c.name) == name) return Rgb(c.r, c.g, c.b);
  return Rgb(128, 128, 128);
}

// CIE Lab of a BGR colour (OpenCV's float conversion: L in [0, 100]).
cv::Vec3f ToLab(const cv::Vec3d& bgr) {
  cv::Mat in(1, 1, CV_32FC3, cv::Scalar(bgr[0] / 255.0, bgr[1] / 255.0, bgr[2] / 255.0)), out;
  cv::cvtColor(in, out, cv::COLOR_BGR2Lab);
  return out.at<cv::Vec3f>(0, 0);
}
cv::Vec3b FromLab(const cv::Vec3f& lab) {
  cv::Mat in(1, 1, CV_32FC3, cv::Scalar(lab[0], lab[1], lab[2])), out;
  cv::cvtColor(in, out, cv::COLOR_Lab2BGR);
  const cv::Vec3f c = out.at<cv::Vec3f>(0, 0);
  return cv::Vec3b(Channel(255.0 * static_cast<double>(c[0])), Channel(255.0 * static_cast<double>(c[1])), Channel(255.0 * static_cast<double>(c[2])));
}
// `from` moved a share `t` of the way to `to`, linearly in Lab; t = 0 returns `from` unchanged.
cv::Vec3b LerpLab(const cv::Vec3b& from, const cv::Vec3d& to, double t) {
  if (t <= 0) return from;
  const cv::Vec3f a = ToLab(cv::Vec3d(from[0], from[1], from[2])), b = ToLab(to);
  return FromLab(a + static_cast<float>(t) * (b - a));
}

// The perspective of the floor plane: tile coordinates (u across, v in depth) of a pixel, as
// the original room computed them (the virtual horizon lies as far above the wall line as the
// bottom row lies below it, so tiles shrink toward the wall).
struct FloorPoint {
  double u = 0, v = 0;   // tile units
  double du = 1, dv = 1;  // tile units per pixel, across and down (for one-pixel grout lines)
};
FloorPoint FloorAt(int x, int y, int w, int h, int wall_floor, int tile) {
  const double span = std::max(1, h - wall_floor);
  auto depth_at = [&](double yy) { return 2 * span / (yy - wall_floor + span); };
  const double depth = depth_at(y);
  FloorPoint p;
  p.u = (x - 0.5 * w) * depth / tile;
  p.v = depth * span / tile;
  p.du = depth / tile;
  p.dv = std::abs(depth_at(y + 1) - depth) * span / tile;
  return p;
}
double Frac(double v) { return v - std::floor(v); }

// Draws `count` wall objects into the room's wall above `wall_floor`: framed pictures,
// cabinets standing on the floor line, doors. The first is a picture behind the head's usual
// place, centred in the image.
void DrawWallObjects(int count, int wall_floor, cv::RNG& rng, cv::Mat* room) {
  const int w = room->cols, h = room->rows;
  std::vector<cv::Rect> placed;
  const cv::Vec3b frames[] = {Rgb(30, 28, 26), Rgb(90, 60, 35), Rgb(190, 160, 80), Rgb(240, 240, 236)};
  const cv::Vec3b paint[] = {Rgb(190, 30, 35), Rgb(30, 50, 120), Rgb(40, 110, 60), Rgb(210, 150, 40),
                             Rgb(30, 30, 34), Rgb(60, 140, 150), Rgb(150, 60, 120), Rgb(220, 210, 190)};
  const cv::Vec3b woods[] = {Rgb(120, 80, 45), Rgb(90, 60, 38), Rgb(150, 110, 70), Rgb(235, 235, 230)};
  auto colour = [](const cv::Vec3b& c) { return cv::Scalar(c[0], c[1], c[2]); };
  for (int k = 0; k < count; ++k) {
    // Pictures half the time, cabinets and doors the rest; the first is always a picture.
    const double kind_draw = rng.uniform(0.0, 1.0);
    const int kind = k == 0 ? 0 : kind_draw < 0.5 ? 0 : kind_draw < 0.8 ? 1 : 2;
    cv::Rect r;
    bool ok = false;
    for (int attempt = 0; attempt < 30 && !ok; ++attempt) {
      if (kind == 0) {
        const int pw = static_cast<int>(rng.uniform(0.08, 0.2) * w), ph = static_cast<int>(pw * rng.uniform(0.6, 1.3));
        const int cx = k == 0 ? static_cast<int>(rng.uniform(0.4, 0.6) * w) : rng.uniform(0, w);
        const int top = static_cast<int>(rng.uniform(0.06, 0.3) * h);
        r = cv::Rect(cx - pw / 2, top, pw, ph);
      } else if (kind == 1) {
        const int cw = static_cast<int>(rng.uniform(0.15, 0.3) * w), ch = static_cast<int>(rng.uniform(0.12, 0.25) * h);
        r = cv::Rect(rng.uniform(-cw / 3, w - 2 * cw / 3), wall_floor - ch, cw, ch);
      } else {
        const int dw = static_cast<int>(rng.uniform(0.11, 0.15) * w), dh = static_cast<int>(rng.uniform(0.45, 0.55) * h);
        r = cv::Rect(rng.uniform(0, std::max(1, w - dw)), wall_floor - dh, dw, dh);
      }
      r.height = std::min(r.height, wall_floor - r.y);
      ok = r.width > 4 && r.height > 4 && r.y >= 0;
      for (const cv::Rect& p : placed) ok = ok && (r & cv::Rect(p.x - 4, p.y - 4, p.width + 8, p.height + 8)).empty();
    }
    if (!ok) continue;
    placed.push_back(r);
    if (kind == 0) {
      const int border = std::max(2, std::min(r.width, r.height) / 10);
      cv::rectangle(*room, r, colour(frames[rng.uniform(0, 4)]), cv::FILLED, cv::LINE_AA);
      const cv::Rect inner(r.x + border, r.y + border, r.width - 2 * border, r.height - 2 * border);
      const cv::Vec3b ground = paint[rng.uniform(0, 8)];
      cv::rectangle(*room, inner, colour(ground), cv::FILLED, cv::LINE_AA);
      // A few shapes of other colours: a disc (head-sized blobs are the point) and bars.
      const int shapes = rng.uniform(1, 4);
      for (int s = 0; s < shapes; ++s) {
        const cv::Vec3b c = paint[rng.uniform(0, 8)];
        const cv::Point centre(inner.x + rng.uniform(0, std::max(1, inner.width)), inner.y + rng.uniform(0, std::max(1, inner.height)));
        if (rng.uniform(0.0, 1.0) < 0.5) {
          const int radius = std::max(2, static_cast<int>(rng.uniform(0.15, 0.35) * std::min(inner.width, inner.height)));
          cv::circle(*room, centre, radius, colour(c), cv::FILLED, cv::LINE_AA);
        } else {
          const cv::Rect bar(centre.x - inner.width / 4, centre.y, inner.width / 2, std::max(2, inner.height / 6));
          cv::rectangle(*room, bar & inner, colour(c), cv::FILLED, cv::LINE_AA);
        }
      }
      // Shapes may spill over the inner edge: the frame is drawn again around them.
      cv::rectangle(*room, r, colour(frames[0]), 1, cv::LINE_AA);
    } else {
      const cv::Vec3b wood = woods[rng.uniform(0, kind == 1 ? 3 : 4)];
      cv::rectangle(*room, r, colour(wood), cv::FILLED, cv::LINE_AA);
      const cv::Scalar edge = colour(wood) * 0.6, knob = cv::Scalar(60, 60, 60);
      cv::rectangle(*room, r, edge, std::max(1, r.width / 60), cv::LINE_AA);
      if (kind == 1) {  // two doors and a top board
        cv::line(*room, {r.x + r.width / 2, r.y + r.height / 8}, {r.x + r.width / 2, r.y + r.height}, edge, 1, cv::LINE_AA);
        cv::line(*room, {r.x, r.y + r.height / 8}, {r.x + r.width, r.y + r.height / 8}, edge, 1, cv::LINE_AA);
        cv::circle(*room, {r.x + r.width / 2 - 5, r.y + r.height / 2}, 2, knob, cv::FILLED, cv::LINE_AA);
        cv::circle(*room, {r.x + r.width / 2 + 5, r.y + r.height / 2}, 2, knob, cv::FILLED, cv::LINE_AA);
      } else {  // two panels and a handle
        const int m = r.width / 6;
        cv::rectangle(*room, cv::Rect(r.x + m, r.y + m, r.width - 2 * m, r.height / 2 - 2 * m), edge, 1, cv::LINE_AA);
        cv::rectangle(*room, cv::Rect(r.x + m, r.y + r.height / 2, r.width - 2 * m, r.height / 2 - m), edge, 1, cv::LINE_AA);
        cv::circle(*room, {r.x + r.width - m, r.y + r.height / 2 - m / 2}, std::max(2, m / 3), knob, cv::FILLED, cv::LINE_AA);
      }
    }
  }
}

}  // namespace

const char* WallPresetName(WallPreset v) {
  switch (v) {
    case WallPreset::kMuted: return "muted";
    case WallPreset::kBeige: return "beige";
    case WallPreset::kGrey: return "grey";
    case WallPreset::kWhite: return "white";
  }
  return "muted";
}
const char* FloorPresetName(FloorPreset v) {
  switch (v) {
    case FloorPreset::kTiles: return "tiles";
    case FloorPreset::kLight: return "light";
    case FloorPreset::kWood: return "wood";
    case FloorPreset::kGrey: return "grey";
  }
  return "tiles";
}
const char* SkinToneName(SkinTone v) {
  switch (v) {
    case SkinTone::kNone: return "none";
    case SkinTone::kLight: return "light";
    case SkinTone::kMedium: return "medium";
    case SkinTone::kTan: return "tan";
    case SkinTone::kBrown: return "brown";
    case SkinTone::kDark: return "dark";
  }
  return "none";
}
const char* PatternName(Pattern v) {
  switch (v) {
    case Pattern::kAuto: return "auto";
    case Pattern::kPlain: return "plain";
    case Pattern::kStripes: return "stripes";
    case Pattern::kChecks: return "checks";
    case Pattern::kDiagonal: return "diagonal";
  }
  return "auto";
}
const char* BackdropName(Backdrop v) {
  switch (v) {
    case Backdrop::kAuto: return "auto";
    case Backdrop::kWall: return "wall";
    case Backdrop::kFloor: return "floor";
  }
  return "auto";
}
const char* DriftShapeName(DriftShape v) { return v == DriftShape::kTriangle ? "triangle" : "ramp"; }

namespace {
template <typename E, size_t N>
bool ParseByName(const std::string& name, const E (&values)[N], const char* (*to_name)(E), E* out) {
  for (E v : values) {
    if (name == to_name(v)) {
      *out = v;
      return true;
    }
  }
  return false;
}
}  // namespace

bool ParseWallPreset(const std::string& name, WallPreset* out) {
  static constexpr WallPreset kAll[] = {WallPreset::kMuted, WallPreset::kBeige, WallPreset::kGrey, WallPreset::kWhite};
  return ParseByName(name, kAll, WallPresetName, out);
}
bool ParseFloorPreset(const std::string& name, FloorPreset* out) {
  static constexpr FloorPreset kAll[] = {FloorPreset::kTiles, FloorPreset::kLight, FloorPreset::kWood, FloorPreset::kGrey};
  return ParseByName(name, kAll, FloorPresetName, out);
}
bool ParseSkinTone(const std::string& name, SkinTone* out) {
  static constexpr SkinTone kAll[] = {SkinTone::kNone, SkinTone::kLight, SkinTone::kMedium,
                                      SkinTone::kTan,  SkinTone::kBrown, SkinTone::kDark};
  return ParseByName(name, kAll, SkinToneName, out);
}
bool ParsePattern(const std::string& name, Pattern* out) {
  static constexpr Pattern kAll[] = {Pattern::kAuto, Pattern::kPlain, Pattern::kStripes, Pattern::kChecks, Pattern::kDiagonal};
  return ParseByName(name, kAll, PatternName, out);
}
bool ParseBackdrop(const std::string& name, Backdrop* out) {
  static constexpr Backdrop kAll[] = {Backdrop::kAuto, Backdrop::kWall, Backdrop::kFloor};
  return ParseByName(name, kAll, BackdropName, out);
}
bool ParseDriftShape(const std::string& name, DriftShape* out) {
  static constexpr DriftShape kAll[] = {DriftShape::kRamp, DriftShape::kTriangle};
  return ParseByName(name, kAll, DriftShapeName, out);
}

bool ParseColour(const std::string& text, cv::Vec3b* bgr) {
  if (text.size() == 7 && text[0] == '#') {
    unsigned r = 0, g = 0, b = 0;
    char tail = 0;
    if (std::sscanf(text.c_str() + 1, "%2x%2x%2x%c", &r, &g, &b, &tail) != 3) return false;
    for (size_t i = 1; i < 7; ++i)
      if (!std::isxdigit(static_cast<unsigned char>(text[i]))) return false;
    *bgr = Rgb(static_cast<int>(r), static_cast<int>(g), static_cast<int>(b));
    return true;
  }
  for (const NamedColour& c : kColours) {
    if (text == c.name) {
      *bgr = Rgb(c.r, c.g, c.b);
      return true;
    }
  }
  return false;
}

std::string ColourNames() {
  std::string s;
  for (const NamedColour& c : kColours) s += (s.empty() ? "" : ", ") + std::string(c.name);
  return s;
}

std::string ColourText(const cv::Vec3b& bgr) {
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", bgr[2], bgr[1], bgr[0]);
  return b;
}

bool ParseGarment(const std::string& spec, Garment* garment, std::string* error) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t colon = spec.find(':', start);
    parts.push_back(spec.substr(start, colon == std::string::npos ? std::string::npos : colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = "'" + spec + "': " + m;
    return false;
  };
  if (parts.size() > 4) return fail("expected COLOUR[:PATTERN[:BACKDROP[:CAMOUFLAGE]]]");
  Garment g;
  if (parts[0] != "auto") {
    if (!ParseColour(parts[0], &g.bgr)) return fail("unknown colour '" + parts[0] + "' (auto, #rrggbb or " + ColourNames() + ")");
    g.auto_colour = false;
  }
  if (parts.size() > 1 && !ParsePattern(parts[1], &g.pattern))
    return fail("unknown pattern '" + parts[1] + "' (auto, plain, stripes, checks, diagonal)");
  if (parts.size() > 2 && !ParseBackdrop(parts[2], &g.camouflage_toward))
    return fail("unknown backdrop '" + parts[2] + "' (auto, wall, floor)");
  if (parts.size() > 3) {
    char* end = nullptr;
    g.camouflage = std::strtod(parts[3].c_str(), &end);
    if (parts[3].empty() || *end != 0 || !(g.camouflage >= 0 && g.camouflage <= 1))
      return fail("camouflage '" + parts[3] + "' is not a number in [0, 1]");
  }
  *garment = g;
  return true;
}

bool AppearanceOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!std::isfinite(wall_floor_y)) return fail("wall_floor_y must be finite");
  if (floor_tile_px < 2) return fail("floor_tile_px must be >= 2");
  if (wall_texture_px < 1) return fail("wall_texture_px must be >= 1");
  if (wall_objects < 0 || wall_objects > 12) return fail("wall_objects must be in [0, 12]");
  if (!std::isfinite(upper_lower_split_y)) return fail("upper_lower_split_y must be finite");
  if (pattern_period_px < 2) return fail("pattern_period_px must be >= 2");
  if (!(camouflage >= 0 && camouflage <= 1)) return fail("camouflage must be in [0, 1]");
  if (!(skin_camouflage <= 1) || std::isnan(skin_camouflage)) return fail("skin_camouflage must be in [0, 1] (or < 0: camouflage)");
  const std::pair<const char*, const Garment*> garments[] = {{"shirt", &shirt}, {"trousers", &trousers}, {"shoes", &shoes}, {"hair", &hair}};
  for (const auto& [name, g] : garments) {
    if (!(g->camouflage <= 1) || std::isnan(g->camouflage))
      return fail(std::string(name) + ".camouflage must be in [0, 1] (or < 0: camouflage)");
  }
  if (!(shading >= 0 && shading <= 1)) return fail("shading must be in [0, 1]");
  if (!(noise_sigma >= 0 && noise_sigma <= 100)) return fail("noise_sigma must be in [0, 100]");
  if (!(drift_amplitude >= 0 && drift_amplitude < 1)) return fail("drift_amplitude must be in [0, 1)");
  if (!(drift_period_frames > 0) || !std::isfinite(drift_period_frames)) return fail("drift_period_frames must be > 0");
  if (!(frame_rate_hz > 0) || !std::isfinite(frame_rate_hz)) return fail("frame_rate_hz must be > 0");
  if (!(drift_rate_per_s >= -1 && drift_rate_per_s <= 1)) return fail("drift_rate_per_s must be in [-1, 1]");
  if (!(gain_min > 0 && gain_min <= 1)) return fail("gain_min must be in (0, 1]");
  if (!(gain_max >= 1 && gain_max <= 3)) return fail("gain_max must be in [1, 3]");
  if (drift_shape == DriftShape::kTriangle && drift_rate_per_s != 0 && gain_min == gain_max)
    return fail("gain_min and gain_max must differ for a triangle drift");
  if (!(gradient >= 0 && gradient <= 0.5)) return fail("gradient must be in [0, 0.5]");
  if (!std::isfinite(gradient_turn_deg_per_s) || std::abs(gradient_turn_deg_per_s) > 3600)
    return fail("gradient_turn_deg_per_s must be in [-3600, 3600]");
  std::string shape_error;
  NoiseOptions shape_only;
  shape_only.shadow = shadow.shape;
  if (!shape_only.IsValid(&shape_error)) return fail(shape_error);  // "shadow.reach_px must be ..."
  if (!(shadow.ratio > 0 && shadow.ratio < 1)) return fail("shadow.ratio must be in (0, 1)");
  if (!(shadow.softness_px >= 0 && shadow.softness_px <= 100)) return fail("shadow.softness_px must be in [0, 100]");
  if (!(shadow.behind >= 0 && shadow.behind <= 3)) return fail("shadow.behind must be in [0, 3]");
  if (!(shake_px >= 0 && shake_px <= 20)) return fail("shake_px must be in [0, 20]");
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
  // The original room's draws come first and in their original order, so that the default
  // options render byte for byte as they always did; everything added since draws from
  // streams of its own.
  cv::RNG rng(NoiseSeed(seed, 0, kRoomStream));
  r.phase_ = rng.uniform(0.0, 2 * std::numbers::pi);

  // A shuffled colour list, so that neighbouring labels (shirt 1, trousers 2) never share a colour.
  constexpr int kNumClothing = static_cast<int>(std::size(kClothing));
  int order[kNumClothing];
  for (int i = 0; i < kNumClothing; ++i) order[i] = i;
  for (int i = kNumClothing - 1; i > 0; --i) std::swap(order[i], order[rng.uniform(0, i + 1)]);
  for (int label = 0; label < 16; ++label) {
    auto& pair = r.palette_[label];
    const auto& c = kClothing[order[label % kNumClothing]];
    const double shade = rng.uniform(0.45, 0.65);  // the pattern's second colour: a darker shade
    for (int k = 0; k < 3; ++k) {
      pair[0][k] = c[k];
      pair[1][k] = Channel(c[k] * shade);
    }
  }

  // The wall: a base colour mottled by bilinearly interpolated random cell values.
  const int w = size.width, h = size.height;
  const int wall_floor = options.wall_floor_y < 0 ? static_cast<int>(0.6 * h)
                                                  : std::clamp(static_cast<int>(options.wall_floor_y), 0, h);
  r.floor_row_ = wall_floor;
  cv::Vec3d wall(rng.uniform(150.0, 180.0), rng.uniform(165.0, 190.0), rng.uniform(175.0, 200.0));
  cv::Vec3d tile_a(rng.uniform(80.0, 100.0), rng.uniform(90.0, 110.0), rng.uniform(100.0, 120.0));
  cv::Vec3d tile_b = tile_a * rng.uniform(1.25, 1.45);
  const int cell = options.wall_texture_px;
  const int cells_x = w / cell + 2, cells_y = h / cell + 2;
  cv::Mat lattice(cells_y, cells_x, CV_64FC1);
  for (int j = 0; j < cells_y; ++j)
    for (int i = 0; i < cells_x; ++i) lattice.at<double>(j, i) = rng.uniform(-18.0, 18.0);

  // Presets: plaster mottled a quarter as strongly as the original room, and a skirting board.
  double mottle = 1;
  int board = 0;
  cv::Vec3d board_colour;
  switch (options.wall) {
    case WallPreset::kMuted: break;
    case WallPreset::kBeige: wall = cv::Vec3d(172, 208, 226); break;
    case WallPreset::kGrey: wall = cv::Vec3d(163, 163, 165); break;
    case WallPreset::kWhite: wall = cv::Vec3d(228, 233, 235); break;
  }
  if (options.wall != WallPreset::kMuted) {
    mottle = 0.25;
    board = std::max(2, h / 60);
    board_colour = options.wall == WallPreset::kWhite ? cv::Vec3d(45, 70, 100)
                   : options.wall == WallPreset::kGrey ? cv::Vec3d(80, 80, 82)
                                                       : cv::Vec3d(232, 236, 238);
  }
  switch (options.floor) {
    case FloorPreset::kTiles: break;
    case FloorPreset::kLight:
      tile_a = cv::Vec3d(202, 210, 214);
      tile_b = cv::Vec3d(186, 193, 198);
      break;
    case FloorPreset::kWood: tile_a = cv::Vec3d(70, 108, 156); break;
    case FloorPreset::kGrey:
      tile_a = cv::Vec3d(146, 144, 142);
      tile_b = cv::Vec3d(128, 127, 126);
      break;
  }
  const uint64_t floor_seed = NoiseSeed(seed, 1, kRoomStream);

  r.background_.create(size, CV_8UC3);
  cv::Vec3d wall_sum(0, 0, 0), floor_sum(0, 0, 0);
  double wall_n = 0, floor_n = 0;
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
        if (y >= wall_floor - board) {
          c = board_colour;
        } else {
          const double m = options.wall == WallPreset::kMuted ? v : v * mottle;
          c = wall + cv::Vec3d(m, m, m);
        }
      } else if (options.floor == FloorPreset::kTiles) {
        // Tiles on a floor plane seen in perspective: the virtual horizon lies as far above the
        // wall line as the bottom row lies below it, so tiles shrink toward the wall.
        const double span = std::max(1, h - wall_floor);
        const double depth = 2 * span / (y - wall_floor + span);  // 1 at the bottom, 2 at the wall
        const int ti = static_cast<int>(std::floor((x - 0.5 * w) * depth / options.floor_tile_px));
        const int tj = static_cast<int>(std::floor(depth * span / options.floor_tile_px));
        c = ((ti + tj) & 1) != 0 ? tile_a : tile_b;
      } else {
        const FloorPoint p = FloorAt(x, y, w, h, wall_floor, options.floor_tile_px);
        if (options.floor == FloorPreset::kWood) {
          // Planks a quarter of a tile wide in depth and two tiles long, rows staggered, each
          // plank its own shade, a fine grain along it and dark seams.
          const double pv = p.v * 4;
          const int row_index = static_cast<int>(std::floor(pv));
          const double pu = p.u / 2 + Hash01(floor_seed, row_index, -1);
          const int plank = static_cast<int>(std::floor(pu));
          const double shade = 0.82 + 0.3 * Hash01(floor_seed, plank, row_index);
          const double grain = 1 + 0.05 * std::sin(2 * std::numbers::pi * (pu * 7 + 3 * Frac(pv) + Hash01(floor_seed, row_index, plank)));
          const bool seam = Frac(pv) < p.dv * 4 * 0.9 || Frac(pu) < p.du / 2 * 0.9;
          c = tile_a * (shade * grain * (seam ? 0.6 : 1.0));
        } else {
          const int ti = static_cast<int>(std::floor(p.u)), tj = static_cast<int>(std::floor(p.v));
          const bool grout = Frac(p.u) < p.du * 0.9 || Frac(p.v) < p.dv * 0.9;
          const double vary = 1 + 0.03 * (Hash01(floor_seed, ti, tj) - 0.5);
          c = (((ti + tj) & 1) != 0 ? tile_a : tile_b) * (grout ? 0.85 : vary);
        }
      }
      row[x] = cv::Vec3b(Channel(c[0]), Channel(c[1]), Channel(c[2]));
      const cv::Vec3b& b = row[x];
      if (y < wall_floor - board) {
        wall_sum += cv::Vec3d(b[0], b[1], b[2]);
        wall_n += 1;
      } else if (y >= wall_floor) {
        floor_sum += cv::Vec3d(b[0], b[1], b[2]);
        floor_n += 1;
      }
    }
  }
  r.wall_mean_ = wall_n > 0 ? wall_sum / wall_n : wall;
  r.floor_mean_ = floor_n > 0 ? floor_sum / floor_n : tile_a;
  if (options.wall_objects > 0) {
    cv::RNG decor(NoiseSeed(seed, 0, kDecorStream));
    DrawWallObjects(options.wall_objects, wall_floor, decor, &r.background_);
  }

  // The dressed person's materials: skin, shirt, trousers, shoes, hair.
  cv::RNG dress(NoiseSeed(seed, 0, kDressStream));
  auto pick = [&](const auto& names) { return Named(names[dress.uniform(0, static_cast<int>(std::size(names)))]); };
  static constexpr const char* kSkinNames[] = {"skin_light", "skin_light", "skin_medium", "skin_tan", "skin_brown", "skin_dark"};
  const cv::Vec3b skin = Named(kSkinNames[static_cast<int>(options.skin)]);
  const Garment* garments[kNumMaterials] = {nullptr, &options.shirt, &options.trousers, &options.shoes, &options.hair};
  for (int m = 0; m < kNumMaterials; ++m) {
    cv::Vec3b first = skin;
    Pattern pattern = Pattern::kPlain;
    Backdrop toward = m == kTrousers || m == kShoes ? Backdrop::kFloor : Backdrop::kWall;
    double camouflage = m == kSkin && options.skin_camouflage >= 0 ? options.skin_camouflage : options.camouflage;
    // Every draw happens whatever the options, so that fixing one garment leaves the others'.
    const cv::Vec3b drawn = m == kShirt      ? pick(kShirtColours)
                            : m == kTrousers ? pick(kTrouserColours)
                            : m == kHair     ? pick(kHairColours)
                                             : pick(kShoeColours);
    const double pattern_draw = dress.uniform(0.0, 1.0);
    const double shade = dress.uniform(0.55, 0.75);
    if (const Garment* g = garments[m]) {
      first = g->auto_colour ? drawn : g->bgr;
      pattern = g->pattern;
      if (pattern == Pattern::kAuto) {
        if (m == kShirt) {
          pattern = static_cast<Pattern>(1 + std::min(3, static_cast<int>(pattern_draw * 4)));  // plain .. diagonal
        } else if (m == kTrousers) {
          pattern = pattern_draw < 0.75 ? Pattern::kPlain : Pattern::kChecks;
        } else {
          pattern = Pattern::kPlain;
        }
      }
      if (g->camouflage_toward != Backdrop::kAuto) toward = g->camouflage_toward;
      if (g->camouflage >= 0) camouflage = g->camouflage;
    }
    cv::Vec3b second = first;
    if (pattern != Pattern::kPlain) {
      for (int k = 0; k < 3; ++k) second[k] = Channel(first[k] * shade);
    }
    const cv::Vec3d& target = toward == Backdrop::kFloor ? r.floor_mean_ : r.wall_mean_;
    r.dress_[m][0] = LerpLab(first, target, camouflage);
    r.dress_[m][1] = pattern == Pattern::kPlain ? r.dress_[m][0] : LerpLab(second, target, camouflage);
    r.dress_pattern_[m] = pattern;
  }
  // Body part (+ 1) -> material; 0 (no part) wears the shirt.
  const bool bare_forearms = !options.long_sleeves;
  for (int p = 0; p < kNumBodyParts; ++p) {
    int m = kShirt;
    switch (static_cast<BodyPart>(p)) {
      case BodyPart::kHead: case BodyPart::kNeck: case BodyPart::kLeftHand: case BodyPart::kRightHand: m = kSkin; break;
      case BodyPart::kLeftForearm: case BodyPart::kRightForearm: m = bare_forearms ? kSkin : kShirt; break;
      case BodyPart::kPelvis: case BodyPart::kLeftThigh: case BodyPart::kLeftShin: case BodyPart::kRightThigh:
      case BodyPart::kRightShin: case BodyPart::kSkirt: m = kTrousers; break;
      case BodyPart::kLeftFoot: case BodyPart::kRightFoot: m = kShoes; break;
      default: m = kShirt; break;
    }
    r.part_material_[p + 1] = static_cast<uint8_t>(m);
  }
  r.part_material_[0] = kShirt;
  r.part_material_[kNumBodyParts + 1] = static_cast<uint8_t>(options.bald ? kSkin : kHair);  // part_image.h's hair value
  for (size_t p = kNumBodyParts + 2; p < std::size(r.part_material_); ++p) r.part_material_[p] = kShirt;

  cv::RNG light(NoiseSeed(seed, 0, kLightStream));
  r.gradient_angle_ = light.uniform(0.0, 2 * std::numbers::pi);
  return r;
}

double AppearanceRenderer::Gain(int64_t frame) const {
  const double wave = 1 + options_.drift_amplitude *
                              std::sin(2 * std::numbers::pi * static_cast<double>(frame) / options_.drift_period_frames + phase_);
  const double rate = options_.drift_rate_per_s;
  if (rate == 0) return wave;
  const double t = static_cast<double>(frame) / options_.frame_rate_hz;
  const double lo = options_.gain_min, hi = options_.gain_max;
  double ramp = 1;
  if (options_.drift_shape == DriftShape::kRamp) {
    ramp = std::clamp(1 + rate * t, lo, hi);
  } else {
    // A triangle wave through 1 at t = 0, heading the rate's way, folded between the bounds:
    // the position along a path of length 2 (hi - lo) that goes lo -> hi -> lo.
    const double span = hi - lo, period = 2 * span;
    const double start = rate > 0 ? 1 - lo : period - (1 - lo);  // where 1 lies on the path, by direction
    const double s = std::fmod(start + std::abs(rate) * t, period);
    ramp = s <= span ? lo + s : hi - (s - span);
  }
  return wave * ramp;
}

double AppearanceRenderer::GainFactor(int64_t frame, double x, double y) const {
  const double g = Gain(frame);
  if (options_.gradient == 0) return g;
  const double angle = gradient_angle_ + options_.gradient_turn_deg_per_s * std::numbers::pi / 180 *
                                             static_cast<double>(frame) / options_.frame_rate_hz;
  const double cx = 0.5 * (background_.cols - 1), cy = 0.5 * (background_.rows - 1);
  const double reach = std::max(1.0, std::hypot(cx, cy));
  return g * (1 + options_.gradient * ((x - cx) * std::cos(angle) + (y - cy) * std::sin(angle)) / reach);
}

cv::Point2d AppearanceRenderer::ShakeOffset(int64_t frame) const {
  if (options_.shake_px <= 0) return {0, 0};
  cv::RNG rng(NoiseSeed(seed_, frame, kShakeStream));
  const double radius = options_.shake_px * std::sqrt(rng.uniform(0.0, 1.0));  // uniform in the disc
  const double angle = rng.uniform(0.0, 2 * std::numbers::pi);
  return {radius * std::cos(angle), radius * std::sin(angle)};
}

void AppearanceRenderer::RenderPlate(int64_t frame, cv::Mat* bgr) const {
  if (options_.gradient == 0) {
    background_.convertTo(*bgr, CV_8UC3, Gain(frame));
    return;
  }
  bgr->create(background_.size(), CV_8UC3);
  for (int y = 0; y < background_.rows; ++y) {
    const cv::Vec3b* in = background_.ptr<cv::Vec3b>(y);
    cv::Vec3b* out = bgr->ptr<cv::Vec3b>(y);
    for (int x = 0; x < background_.cols; ++x) {
      const double g = GainFactor(frame, x, y);
      for (int k = 0; k < 3; ++k) out[x][k] = Channel(in[x][k] * g);
    }
  }
}

Status AppearanceRenderer::Render(const cv::Mat& mask, const cv::Mat* parts, int64_t frame, cv::Mat* bgr) const {
  return Render(mask, parts, AppearanceScene{}, frame, bgr);
}

Status AppearanceRenderer::Render(const cv::Mat& mask, const cv::Mat* parts, const AppearanceScene& scene,
                                  int64_t frame, cv::Mat* bgr) const {
  if (bgr == nullptr) return InvalidArgumentError("appearance: no output frame given");
  if (mask.size() != background_.size() || mask.type() != CV_8UC1) {
    return InvalidArgumentError("appearance: the mask must be CV_8UC1 of the renderer's frame size");
  }
  if (parts != nullptr && (parts->size() != mask.size() || parts->type() != CV_8UC1)) {
    return InvalidArgumentError("appearance: the part image must be CV_8UC1 of the mask's size");
  }
  if (scene.shade != nullptr && (scene.shade->size() != mask.size() || scene.shade->type() != CV_8UC1)) {
    return InvalidArgumentError("appearance: the shade image must be CV_8UC1 of the mask's size");
  }
  const bool dressed = options_.skin != SkinTone::kNone;
  if (dressed && parts == nullptr) {
    return InvalidArgumentError("appearance: a dressed person (skin '" + std::string(SkinToneName(options_.skin)) +
                                "') needs the part image (part_image.h)");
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

  // The room, shifted by the shake into the output itself (no scratch image).
  const cv::Point2d shake = ShakeOffset(frame);
  const bool shaken = shake.x != 0 || shake.y != 0;
  if (shaken) {
    const cv::Matx23d shift(1, 0, shake.x, 0, 1, shake.y);
    cv::warpAffine(background_, *bgr, shift, background_.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  } else {
    bgr->create(mask.size(), CV_8UC3);
  }
  const cv::Mat& room = shaken ? *bgr : background_;

  // The cast shadow's outline (noise.h's geometry), extended behind the feet and softened.
  CastShadowGeometry shadow;
  if (options_.shadow.shape.strength > 0)
    shadow = ComputeCastShadow(options_.shadow.shape, scene.feet, scene.floor_y, scene.shadow_seed);
  const double soft = options_.shadow.softness_px;
  const double behind = options_.shadow.behind;
  const double darken = 1 - options_.shadow.ratio;
  int shadow_y0 = 0, shadow_y1 = -1, shadow_x0 = 0, shadow_x1 = -1;
  if (shadow.present) {
    const double pad = soft;
    shadow_x0 = std::max(0, static_cast<int>(std::ceil(shadow.left - pad)));
    shadow_x1 = std::min(mask.cols - 1, static_cast<int>(std::floor(shadow.right + pad)));
    shadow_y0 = std::max(floor_row_, static_cast<int>(std::ceil(shadow.floor_y - behind * shadow.depth - pad)));
    shadow_y1 = std::min(mask.rows - 1, static_cast<int>(std::ceil(shadow.floor_y)) +
                                            static_cast<int>(std::ceil(shadow.depth + pad)));
  }
  const int shadow_top = static_cast<int>(std::ceil(shadow.floor_y));
  auto shadow_factor = [&](int x, int y) {
    const double t = (x - shadow.centre) / shadow.half;
    const double extent = std::sqrt(std::max(0.0, 1 - t * t));
    double alpha;
    if (soft <= 0) {
      // Hard: exactly the pixels AddCastShadow fills (plus the rows behind the feet).
      const bool in_x = x >= std::ceil(shadow.left) && x <= std::floor(shadow.right);
      const int below = static_cast<int>(std::lround(shadow.depth * extent));
      const int above = static_cast<int>(std::lround(behind * shadow.depth * extent));
      alpha = in_x && y <= shadow_top + below && y >= shadow_top - above ? 1 : 0;
    } else {
      // Soft: a linear fade of width `soft` across the outline, along x and along y.
      const double dx = std::min(x - shadow.left, shadow.right - x);
      const double dy = y >= shadow_top ? shadow_top + shadow.depth * extent - y : y - (shadow_top - behind * shadow.depth * extent);
      alpha = std::clamp(dx / soft + 0.5, 0.0, 1.0) * std::clamp(dy / soft + 0.5, 0.0, 1.0);
    }
    return 1 - darken * alpha;
  };

  const double gain = Gain(frame);
  const double shading = options_.shading;
  const bool graded = options_.gradient != 0;
  const double sigma = options_.noise_sigma;
  cv::RNG rng(NoiseSeed(seed_, frame, kSensorStream));
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    const uint8_t* p = parts != nullptr ? parts->ptr<uint8_t>(y) : nullptr;
    const uint8_t* lit = dressed && scene.shade != nullptr ? scene.shade->ptr<uint8_t>(y) : nullptr;
    const cv::Vec3b* back = room.ptr<cv::Vec3b>(y);
    cv::Vec3b* out = bgr->ptr<cv::Vec3b>(y);
    const bool shadow_row = y >= shadow_y0 && y <= shadow_y1;
    for (int x = 0; x < mask.cols; ++x) {
      cv::Vec3b c = back[x];
      double light = graded ? GainFactor(frame, x, y) : gain;
      if (m[x] != 0) {
        const int label = p != nullptr ? p[x] : (y < split ? 1 : 2);
        const int u = FloorDiv(x - ax, half), v = FloorDiv(y - ay, half);
        Pattern pattern;
        const cv::Vec3b* pair;
        if (dressed) {
          const int material = part_material_[std::min(label, 31)];
          pattern = dress_pattern_[material];
          pair = dress_[material];
        } else {
          pattern = label % 3 == 0 ? Pattern::kStripes : label % 3 == 1 ? Pattern::kChecks : Pattern::kDiagonal;
          pair = palette_[label % 16];
        }
        int bit = 0;
        switch (pattern) {
          case Pattern::kStripes: bit = v & 1; break;        // horizontal stripes
          case Pattern::kChecks: bit = (u + v) & 1; break;  // checks
          case Pattern::kDiagonal: bit = FloorDiv(x - ax + y - ay, half) & 1; break;  // diagonal stripes
          default: break;
        }
        c = pair[bit];
        if (lit != nullptr) light *= 1 - shading * (1 - lit[x] * (1.0 / 255));
      } else if (shadow_row && x >= shadow_x0 && x <= shadow_x1) {
        light *= shadow_factor(x, y);
      }
      for (int k = 0; k < 3; ++k) {
        const double noise = sigma > 0 ? rng.gaussian(sigma) : 0.0;
        out[x][k] = Channel(c[k] * light + noise);
      }
    }
  }
  return Status::Ok();
}

}  // namespace geomocap::synth
