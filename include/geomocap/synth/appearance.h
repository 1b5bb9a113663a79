// RGB frames for a synthetic sequence: the silhouette dressed over a textured static room, with
// sensor noise, lighting that changes over time, a cast shadow and camera shake.
//
// The segmentation stage (thesis 2.2) works on colour frames against a learned background;
// these frames give it the difficulties of real footage in a controlled, exactly repeatable
// form. Everything depends only on the seed and the frame index.
//
// Two ways to dress the silhouette:
//   - abstract (skin = kNone, the default): a strongly coloured procedural pattern per clothing
//     label, far from the muted room. The easy case, kept byte for byte as it always rendered.
//   - dressed (a skin tone): bare skin on the head, neck, hands (and forearms with short
//     sleeves), a shirt, trousers and shoes, chosen per body part from a part image
//     (part_image.h), so clothing follows the limbs. `camouflage` pulls every garment's colour
//     and the skin's toward the room behind them (Lab), the failure real footage shows: skin
//     before a beige wall, light trousers on a light floor, grey on grey.
// The room can be the old muted one or a preset (beige or grey wall, light, wood or grey floor)
// with framed pictures and furniture, so the background has strong local structure of its own.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"
#include "geomocap/synth/noise.h"

namespace geomocap::synth {

enum class WallPreset {
  kMuted,  // a random muted plaster colour, strongly mottled (the original room)
  kBeige,  // warm beige plaster, lightly mottled, a skirting board
  kGrey,   // mid grey plaster
  kWhite,  // off-white plaster
};
enum class FloorPreset {
  kTiles,  // random dark tiles with a strong checker (the original room)
  kLight,  // light stone tiles of low contrast, thin grout lines
  kWood,   // brown planks in staggered rows with grain
  kGrey,   // mid grey tiles
};
enum class SkinTone { kNone, kLight, kMedium, kTan, kBrown, kDark };
enum class Pattern { kAuto, kPlain, kStripes, kChecks, kDiagonal };
// Where a garment's camouflage takes its colour from. kAuto: the floor for trousers and shoes
// (shins and feet are mostly seen against it), the wall for the shirt and the skin.
enum class Backdrop { kAuto, kWall, kFloor };
// The lighting ramp's shape: kRamp goes from gain 1 at the rate and stops at the bound it
// reaches; kTriangle goes back and forth between the bounds at the rate.
enum class DriftShape { kRamp, kTriangle };

// Names for options parsers: "muted", "beige", ...; "tiles", "light", "wood", "grey"; "none",
// "light", "medium", "tan", "brown", "dark"; "auto", "plain", "stripes", "checks", "diagonal";
// "auto", "wall", "floor"; "ramp", "triangle".
const char* WallPresetName(WallPreset v);
const char* FloorPresetName(FloorPreset v);
const char* SkinToneName(SkinTone v);
const char* PatternName(Pattern v);
const char* BackdropName(Backdrop v);
const char* DriftShapeName(DriftShape v);
bool ParseWallPreset(const std::string& name, WallPreset* out);
bool ParseFloorPreset(const std::string& name, FloorPreset* out);
bool ParseSkinTone(const std::string& name, SkinTone* out);
bool ParsePattern(const std::string& name, Pattern* out);
bool ParseBackdrop(const std::string& name, Backdrop* out);
bool ParseDriftShape(const std::string& name, DriftShape* out);

// A colour by name ("beige", "light_grey", "denim", ... ColourNames()) or "#rrggbb"; false when
// neither. BGR out.
bool ParseColour(const std::string& text, cv::Vec3b* bgr);
// The named colours ParseColour knows, for messages and help.
std::string ColourNames();
std::string ColourText(const cv::Vec3b& bgr);  // "#rrggbb"

// One garment of a dressed person.
struct Garment {
  bool auto_colour = true;   // true: a colour drawn from the seed among the garment's usual ones
  cv::Vec3b bgr{128, 128, 128};  // the colour when !auto_colour
  Pattern pattern = Pattern::kAuto;  // kAuto: drawn from the seed (shoes, hair: plain)
  Backdrop camouflage_toward = Backdrop::kAuto;
  double camouflage = -1;    // [0, 1], this garment's own; < 0 = AppearanceOptions::camouflage
};

// "COLOUR[:PATTERN[:BACKDROP[:CAMOUFLAGE]]]" (COLOUR "auto", a name or #rrggbb; PATTERN and
// BACKDROP by name, "auto" when left out; CAMOUFLAGE a number in [0, 1]) into `garment`; false
// with a message naming the bad part.
bool ParseGarment(const std::string& spec, Garment* garment, std::string* error);

// The cast shadow on the floor in the colour frames (thesis Fig. 2.9): the geometry of the mask
// noise model (noise.h ShadowOptions: an ellipse under the feet on the floor line, spanning
// the feet and `reach_px` beside them, `depth_px` below; `strength` scales both, 0 = none; the
// same jitter draws for the same seed), extended `behind` of its depth above the floor line
// (behind the feet), with a soft edge, darkening floor pixels outside the person to `ratio` of
// their brightness at its core. The colour is kept: the three channels are scaled alike, so the
// floor's texture and hue stay. With softness 0 and behind 0 it darkens exactly the pixels the
// mask noise model adds.
struct CastShadowOptions {
  ShadowOptions shape;        // strength 0 = no shadow
  double ratio = 0.6;         // (0, 1): brightness kept at the core; 0.5-0.8 as real shadows
  double softness_px = 3;     // image pixels, [0, 100]: width of the edge over which it fades
  double behind = 1.5;        // [0, 3]: reach above the floor line (behind the feet), share of the depth below it
};

struct AppearanceOptions {
  // The room: a plastered wall above a floor.
  double wall_floor_y = -1;     // image pixels, y down: where the wall meets the floor; < 0 = 0.6 * height
  int floor_tile_px = 32;       // image pixels: width of a floor tile (plank: 4 x) at the bottom row, >= 2
  int wall_texture_px = 12;     // image pixels: cell size of the wall's mottled texture, >= 1
  WallPreset wall = WallPreset::kMuted;
  FloorPreset floor = FloorPreset::kTiles;
  // Framed pictures, cabinets and doors on the wall, [0, 12]; the first is a picture behind
  // the head's usual place (a red or dark picture there must not become a head).
  int wall_objects = 0;

  // The abstract clothing: a procedural pattern (stripes, checks or diagonal stripes with two
  // colours) per clothing label, anchored at the silhouette's centroid so that it moves with the
  // body. Without a part image, rows above `upper_lower_split_y` wear label 1 (shirt) and the
  // others label 2 (trousers).
  double upper_lower_split_y = -1;  // image pixels, y down; < 0 = the silhouette's centroid row
  int pattern_period_px = 8;        // image pixels: period of every clothing pattern, >= 2

  // The dressed person (skin != kNone): the part image Render() takes must then hold
  // BodyPart index + 1 per person pixel (part_image.h).
  SkinTone skin = SkinTone::kNone;
  bool long_sleeves = false;   // false: bare forearms
  Garment shirt, trousers, shoes;
  Garment hair;                // the top of the head; auto: black, browns, blond, grey
  bool bald = false;           // true: no hair, the whole head is skin
  // [0, 1]: every garment's two colours, the hair's and the skin's are moved this far toward
  // the mean colour of the wall or floor behind them, linearly in CIE Lab. 0 = as chosen;
  // 0.5-0.8 = the hard cases of real footage; 1 = the backdrop's mean colour, plain. A
  // garment's own `camouflage` (and skin_camouflage) overrides it.
  double camouflage = 0;
  double skin_camouflage = -1;  // [0, 1]; < 0 = camouflage
  // [0, 1]: how much the part image's shade (part_image.h) darkens the dressed person: a pixel
  // lit by L in [0.35, 1] takes 1 - shading (1 - L) of its colour's brightness.
  double shading = 0.35;

  // The sensor and the light. The gain of a frame is the product of a sinusoid and a ramp;
  // a linear gradient across the image, turning slowly, multiplies it per pixel.
  double noise_sigma = 2.0;           // grey levels (0..255), per channel, Gaussian; 0 = none
  double drift_amplitude = 0.08;      // relative: 1 + amplitude * sin(2 pi frame / period + phase), [0, 1)
  double drift_period_frames = 300;   // frames, > 0; the phase is drawn from the seed
  double frame_rate_hz = 30;          // frames per second: the time base of the rates below, > 0
  double drift_rate_per_s = 0;        // gain change per second, [-1, 1]; sign = first direction; 0 = none
  DriftShape drift_shape = DriftShape::kRamp;
  double gain_min = 0.6, gain_max = 1.4;  // bounds of the ramp, 0 < min <= 1 <= max <= 3
  double gradient = 0;                // [0, 0.5]: relative gain change from the image centre to its corners
  double gradient_turn_deg_per_s = 20;  // degrees per second the gradient's direction turns; start from the seed

  CastShadowOptions shadow;

  // Camera shake: each frame's room is shifted by a sub-pixel offset drawn uniformly in a disc
  // of this radius (image pixels, [0, 20]; independently per frame), the person staying where the
  // truth puts it: the misregistration a shaking camera gives the frame against a plate
  // photographed without it. 0 = none.
  double shake_px = 0;

  // False with a message naming the field when a value is out of range.
  bool IsValid(std::string* error) const;
};

// The per-frame facts the cast shadow needs, in image pixels (origin top-left, y down).
struct AppearanceScene {
  std::span<const cv::Point2d> feet;  // where each sole is (the toe tips of the truth)
  double floor_y = -1;                // the floor line under the feet; < 0 = no shadow
  uint64_t shadow_seed = 0;           // the jitter's seed: NoiseSeed(noise seed, frame, 0) matches the mask noise
  const cv::Mat* shade = nullptr;     // dressed: RasteriseParts' shade (CV_8UC1 of the frame size); null = flat
};

// Renders frames of one sequence. Create() builds the static room once; Render() is then
// allocation-free once `bgr` has the frame size (with shake, but for what OpenCV's warp may
// allocate inside).
class AppearanceRenderer {
 public:
  // Errors: invalid options, an empty size.
  static StatusOr<AppearanceRenderer> Create(cv::Size size, const AppearanceOptions& options, uint64_t seed);

  // Frame `frame` (>= 0) of the sequence into `bgr` (CV_8UC3, reused through create()).
  // `mask`: CV_8UC1 of the frame size, non-zero = person. `parts` (optional): CV_8UC1 of the
  // frame size; abstract clothing: a clothing label per person pixel (any value; each value gets
  // its own pattern, for instance the region bits of docs/GROUND_TRUTH.md); dressed: BodyPart + 1
  // (required then). Errors: size or type mismatches, a null `bgr`, a dressed renderer without
  // parts.
  Status Render(const cv::Mat& mask, const cv::Mat* parts, int64_t frame, cv::Mat* bgr) const;
  // The same with the scene the cast shadow needs.
  Status Render(const cv::Mat& mask, const cv::Mat* parts, const AppearanceScene& scene, int64_t frame,
                cv::Mat* bgr) const;

  // The empty room as frame `frame` lights it (gain and gradient; no sensor noise, no shake, no
  // shadow): the plate a user photographs before stepping in.
  void RenderPlate(int64_t frame, cv::Mat* bgr) const;

  // The global lighting gain of a frame (1 = the room as built): sinusoid x ramp.
  double Gain(int64_t frame) const;
  // The shake offset of a frame, image pixels (the room is drawn shifted by it).
  cv::Point2d ShakeOffset(int64_t frame) const;

  // The room as built (BGR, CV_8UC3), before lighting and sensor noise.
  const cv::Mat& background() const { return background_; }
  // Mean BGR of the bare wall (before pictures and furniture) and of the floor: camouflage's targets.
  const cv::Vec3d& wall_mean() const { return wall_mean_; }
  const cv::Vec3d& floor_mean() const { return floor_mean_; }
  // The first row of the floor (image pixels).
  int floor_row() const { return floor_row_; }
  // The two colours of the dressed person's materials after camouflage (BGR): 0 skin, 1 shirt,
  // 2 trousers, 3 shoes, 4 hair; [1] == [0] for plain ones.
  static constexpr int kNumMaterials = 5;
  const cv::Vec3b* material(int k) const { return dress_[k]; }

 private:
  AppearanceRenderer() = default;
  double GainFactor(int64_t frame, double x, double y) const;  // Gain x the gradient at a pixel
  AppearanceOptions options_;
  uint64_t seed_ = 0;
  double phase_ = 0;           // radians, of the sinusoid
  double gradient_angle_ = 0;  // radians, of the gradient's direction at frame 0
  cv::Mat background_;
  cv::Vec3d wall_mean_, floor_mean_;
  int floor_row_ = 0;
  cv::Vec3b palette_[16][2];   // abstract clothing: two colours per clothing label (label % 16)
  cv::Vec3b dress_[kNumMaterials][2];  // dressed: skin, shirt, trousers, shoes, hair
  Pattern dress_pattern_[kNumMaterials] = {Pattern::kPlain, Pattern::kPlain, Pattern::kPlain, Pattern::kPlain, Pattern::kPlain};
  uint8_t part_material_[32] = {};  // BodyPart + 1 -> material index
};

}  // namespace geomocap::synth
