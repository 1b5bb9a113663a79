// Readers for the ground truth that `geomocap synth` writes beside each rendered view
// (docs/GROUND_TRUTH.md is the contract): truth.json (tips and visibility per frame) and the
// per-frame label-region bit masks regions/regions_NNNNN.png.
//
// The region images are decoded with OpenCV inside the implementation only: what crosses this
// header is a plain byte mask, so the metric (metric.h) is tested on hand-made masks and any
// tool can score a sequence without seeing an OpenCV type.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"

namespace geomocap::eval {

// The five crucial-point labels, in region-bit order: label k owns bit (1 << k) of a region
// mask (GROUND_TRUTH.md). Sides are the subject's anatomical sides (DESIGN.md).
inline constexpr int kNumLabels = 5;
inline constexpr std::array<std::string_view, kNumLabels> kLabelNames = {"head", "left_hand", "right_hand",
                                                                        "left_foot", "right_foot"};
inline constexpr int kHead = 0;
inline constexpr int kLeftHand = 1;
inline constexpr int kRightHand = 2;
inline constexpr int kLeftFoot = 3;
inline constexpr int kRightFoot = 4;

// Index of `name` in kLabelNames, or -1.
int LabelIndex(std::string_view name);

// One frame's label regions: bits[y * width + x] has bit (1 << k) set where the region of label
// k lies (regions may overlap). Image pixels, origin top-left, y down; row-major, no padding.
struct RegionMask {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> bits;

  // True when the sizes agree (bits.size() == width * height, both positive).
  bool Validate() const;
  // The byte at (x, y); 0 outside the image.
  uint8_t at(int x, int y) const;
};

// The rule behind TruthFrame::visible (docs/GROUND_TRUTH.md).
enum class VisibilityRule {
  kOverlap,     // truth.json version 1: at least half of the region near the tip lies off the
                // rest of the body; a hand laid against the hip counts as visible
  kProtrusion,  // version 2: that, and the tip stands at least the margin off the rest of the body
};
const char* VisibilityRuleName(VisibilityRule rule);  // "overlap", "protrusion"

// One frame of truth.json: where each extremity ends and whether it sticks out of the silhouette.
struct TruthFrame {
  int frame = -1;                              // 0-based index, names regions_NNNNN.png
  std::array<ImagePoint, kNumLabels> tips{};   // image pixels of each extremity's end, always given
  std::array<bool, kNumLabels> visible{};      // GroundTruth::visibility's rule: what the metric scores
  // The overlap rule (version 1's "visible"). Version 2 files carry it as "visible_overlap";
  // when a file has no such field this equals `visible` and GroundTruth::has_visible_overlap
  // is false.
  std::array<bool, kNumLabels> visible_overlap{};
  // Pixels from the tip to the rest of the body (version 2 "clearance_px"); NaN when absent.
  std::array<double, kNumLabels> clearance_px{};
  double body_height_px = 0;                   // standing height in the image; 0 when absent
  std::vector<ImagePoint> joints_2d;           // per GroundTruth::joint_names; empty when the file has none
  std::vector<std::array<double, 3>> joints_3d;  // the same joints in the world, metres; empty when none
  // Per GroundTruth::role_names: the body's role points (hips, ..., head top, hand tips, toe
  // tips; the renderer's body, whatever the skeleton), world, metres; empty when none.
  std::vector<std::array<double, 3>> roles_3d;
};

// What the metric and the pose evaluations need from truth.json (silhouette areas are not read
// here).
struct GroundTruth {
  int version = 2;              // truth.json "version": 1 or 2
  VisibilityRule visibility = VisibilityRule::kProtrusion;  // version 1: kOverlap
  double visibility_margin = 0;  // version 2 "visibility"."margin" (share of the height); 0 for version 1
  bool has_visible_overlap = false;  // the frames carry "visible_overlap" (version 1: trivially, it is "visible")
  std::string view;             // "front", "side", or "" when the file has no "view"
  int image_width = 0;          // pixels; every region mask must have this size
  int image_height = 0;
  double frame_rate_hz = 0;     // 0 when the file has none
  std::vector<std::string> joint_names;  // the skeleton's joints, order of joints_2d; may be empty
  std::vector<std::string> role_names;   // "hips", ..., "right_toe" (rig/rig_json.h roles); may be empty
  std::vector<TruthFrame> frames;  // strictly increasing `frame`, at least one
};

// Parses truth.json text. Strict: "version" must be 1 or 2, "image_size" [w, h] positive integers,
// "labels" exactly kLabelNames in that order (it fixes the region bits), every frame an object
// with an integer "frame" (strictly increasing, >= 0), "tips" holding [x, y] finite numbers
// and "visible" holding a boolean for every label; "joint_names" (strings) and each frame's
// "joints_2d" ([x, y]) and "joints_3d" ([x, y, z]), one per name, are optional, and so are "role_names" with each frame's
// "roles_3d". Version 2 adds, all optional: "visibility" {"rule": "protrusion", "margin":
// share in [0, 0.5]} and per frame "visible_overlap" (a boolean per label), "clearance_px" (a
// non-negative number per label) and "body_height_px" (a positive number). In a version 1 file
// "visible" is the overlap rule and is read into both `visible` and `visible_overlap`, so that
// old renders still score (by the old rule; re-render for the new one). Errors name `name` and the field:
// "truth.json: frames[12].tips.left_hand: expected [x, y]".
StatusOr<GroundTruth> ParseTruthJson(const std::string& text, const std::string& name);

// Reads `view_dir`/truth.json.
StatusOr<GroundTruth> ReadTruthJson(const std::filesystem::path& view_dir);

// `view_dir`/regions/regions_NNNNN.png (five digits, zero-padded).
std::filesystem::path RegionMaskPath(const std::filesystem::path& view_dir, int frame);

// Decodes a region PNG: 8-bit, one channel, exactly `expected_width` x `expected_height`, and
// no bit above bit 4 set (those would be labels this build does not know). Errors name the file.
StatusOr<RegionMask> ReadRegionMask(const std::filesystem::path& path, int expected_width, int expected_height);

}  // namespace geomocap::eval
