// Intra-image labelling (thesis 2.4.3): each frame's crucial points become head, hands and feet
// from geodesic distances along the pruned skeleton, the torso axis and a few anatomical tests,
// without any temporal information. Plain data in (core/intra_features.h), plain data out: this
// module links no image library and is tested on numbers.
//
//   5 points: row sums of the classification table (Table 2.2) are the scores; the two highest
//             are the feet group, the other three the head-hands group (verified: the lowest
//             point is a foot, and a hand-like feet member by eq 2.16-2.18 is swapped for a
//             foot-like point, IntraOptions::verify_feet). The head is the point
//             of that group whose direction from the CoG is closest to the torso axis
//             (eq 2.12-2.15); the other two are hands.
//   4, 3:     the lowest point is a foot; the head is chosen by the torso axis among the others;
//             every remaining point C takes the three tests of eq 2.16-2.18 (two of three
//             affirmative -> hand, else foot). With one foot found, the lowest point is the
//             joined feet (2.3.3) and labels both feet. (Fig. 2.18 b, c)
//   2:        head by the torso axis, the other point is the joined feet (Fig. 2.18 d).
//   1, 0:     outside the thesis's range; defined here: one point above the CoG is the head,
//             below it the joined feet; no point, no label.
//   > 5:      the strongest five (intensity) are used.
// Left and right follow DESIGN.md: the subject faces the camera, so the subject's right side is
// on the image's left of the torso axis (oriented from the feet to the head).
// Reliability (eq 4.1): RC = 5 + N_c + N_l, at most 10, per frame.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "geomocap/core/intra_features.h"

namespace geomocap::label {

// The five extremities, in the order of the track file and of eval's region bits.
enum class Extremity { kHead = 0, kLeftHand, kRightHand, kLeftFoot, kRightFoot };
inline constexpr int kNumExtremities = 5;
inline constexpr std::array<std::string_view, kNumExtremities> kExtremityNames = {
    "head", "left_hand", "right_hand", "left_foot", "right_foot"};

// The labelling configurations of Fig. 2.18 (plus the degenerate ones this code defines).
enum class Configuration {
  kNone,               // no crucial point
  kSingle,             // one point (head or joined feet)
  kHeadFeet,           // 2 points
  kHeadHandFeet,       // 3 points, joined feet
  kHeadFootFoot,       // 3 points
  kHeadHandHandFeet,   // 4 points, joined feet
  kHeadHandFootFoot,   // 4 points
  kHeadHandHandFootFoot,  // 5 points
};
std::string_view ConfigurationName(Configuration c);

// The three tests of eq 2.16-2.18 on a point C that is neither the lowest point nor the head.
// Distances in pixels; y in image pixels (y down).
struct HandTestInput {
  double l1 = 0;        // geodesic distance from the CoG's projection to the lowest point (the leg)
  double l2 = 0;        // geodesic distance from the CoG's projection to C
  double dy = 0;        // vertical distance from C up to the lowest point: foot_y - C_y
  double cog_down = 0;  // vertical distance from the CoG down to the silhouette's lowest row
  double c_y = 0;       // C's row
  double cog_y = 0;     // the CoG's row
};
struct HandTestResult {
  bool farther_than_leg = false;  // eq 2.16: l2 > l1 + tau, tau = l1 / 3
  bool high_above_foot = false;   // eq 2.17: dy > cog_down / 2
  bool above_cog = false;         // eq 2.18: C above the CoG. The thesis writes C_y > CoG_y with y
                                  // up (its Fig. 2.19 point below the CoG fails); in image rows
                                  // that is c_y < cog_y
  int affirmative = 0;
  bool hand = false;              // at least two of three
};
// `tau_fraction` is the security coefficient tau / l1 (the thesis's 1/3).
HandTestResult RunHandTests(const HandTestInput& in, double tau_fraction = 1.0 / 3.0);

struct IntraOptions {
  double tau_fraction = 1.0 / 3.0;  // eq 2.16 security coefficient tau = tau_fraction * l1
  int max_points = 5;               // more points than this: keep the strongest (intensity)
  // 5 points: check the two highest scores against the lowest point with the hand tests and
  // swap a hand-like member for a foot-like point of the other group (thesis 4.1.2's
  // "hypothesis-verification"). Off = Table 2.2 scores alone.
  bool verify_feet = true;
  // Head choice by the torso angle (thesis 2.4.3); when the two best points are within this
  // many degrees of each other (a hand raised beside the head), the one with the smaller
  // Table 2.2 score (geodesically central) is the head. 0 (default) = the angle alone, as the
  // thesis does: 15 degrees scored worse on the benchmark suite (docs/ACCURACY.md).
  double head_tie_deg = 0.0;

  bool IsValid(std::string* error) const;
};

struct LabelledPoint {
  bool present = false;
  ImagePoint position;  // image pixels
  float intensity = 0;  // of the crucial point (dynamics, geodesic pixels)
  int source = -1;      // index into IntraFeatures::points
};

struct LabelledFrame {
  int frame = -1;
  std::array<LabelledPoint, kNumExtremities> labels{};  // kExtremityNames order
  Configuration configuration = Configuration::kNone;
  int points_used = 0;   // N_c: crucial points classified (at most max_points)
  int loops = 0;         // N_l
  int reliability = 5;   // eq 4.1: min(10, 5 + N_c + N_l)
  bool feet_joined = false;  // one point labels both feet
};

// Labels one frame. Never fails: every input (no point, one, more than five, unreachable
// distances, no torso axis) has a defined output; `out` is overwritten.
void LabelIntra(const IntraFeatures& features, const IntraOptions& options, LabelledFrame* out);

// The track file (DESIGN.md) with the per-frame reliability as an extra column that eval's
// reader ignores: one row per present label, in kExtremityNames order.
inline constexpr char kTrackCsvHeader[] = "frame,label,x,y,intensity,reliability";
void AppendTrackRows(const LabelledFrame& frame, std::string* out);

}  // namespace geomocap::label
