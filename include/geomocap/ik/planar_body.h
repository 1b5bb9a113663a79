// The 2D animation model of thesis 4.2.2: the vitruvian body (Fig. 3.4) in the image plane of
// one camera, placed every frame from the silhouette's measures and bent by planar two-link IK
// (ik/two_link.h) toward the labelled crucial points.
//
//   torso      along the silhouette's torso axis (thesis 2.4.3) through the centre of gravity;
//              hips and shoulders on it at the rig's heights, the shoulders and hip joints
//              offset sideways by the rig's half widths
//   limbs      each arm from its shoulder to its hand point, each leg from its hip joint to its
//              foot point; of the two solutions the one inside the limb's planar ranges
//              (rigs/limits/planar_2d.json), then the one nearest the previous frame
//   missing    a limb whose point is not there keeps its previous pose (or hangs at rest) and is
//              flagged `held`
//
// Proportions are fractions of the standing height from the rig file's rest pose (T-pose, Y up;
// DESIGN.md), so any rig with the bone-map roles works; lengths in pixels follow from the
// subject's standing height in pixels, fixed for the clip (PlanarBodyFitter measures it).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/ik/two_link.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::ik {

enum class Limb { kLeftArm, kRightArm, kLeftLeg, kRightLeg };
inline constexpr int kNumLimbs = 4;
const char* LimbName(Limb limb);  // "left_arm", ...

// Planar ranges of one limb (rigs/limits/planar_2d.json), radians. link1 is measured from the
// torso axis pointing down (hips-ward), counter-clockwise with x right and y UP (the subject's
// left on the image's right: they face the camera); bend is link 2 relative to link 1.
struct PlanarLimbLimits {
  double link1_min = -std::numbers::pi, link1_max = std::numbers::pi;
  double bend_min = -std::numbers::pi, bend_max = std::numbers::pi;
  // Without a previous frame, the side the middle joint prefers: "down" (elbows) or "outward"
  // (knees, away from the body's midline).
  bool prefer_down = true;
};

struct PlanarLimits {
  std::string name;
  double cog_height = 0.55;  // the centre of gravity's height, fraction of the standing height
  std::array<PlanarLimbLimits, kNumLimbs> limbs;
};

// Reads rigs/limits/planar_2d.json. NotFound, or DataError naming the file and the field.
StatusOr<PlanarLimits> LoadPlanarLimits(const std::filesystem::path& path);
StatusOr<PlanarLimits> ParsePlanarLimits(std::string_view text, const std::string& name);

// The model: heights and widths as fractions of the standing height, each limb's chain.
struct PlanarBody {
  double hip_height = 0.5, shoulder_height = 0.8, cog_height = 0.55;
  double shoulder_half_width = 0.11, hip_half_width = 0.055;
  std::array<TwoLinkChain, kNumLimbs> limbs;  // l1, l2 in fractions of the height
  std::array<bool, kNumLimbs> prefer_down{};
};

// From a rig's rest pose through its bone map (roles hips, left/right shoulder, elbow, wrist,
// hand tip, hip, knee, ankle, toe, head top): heights relative to the sole (the lowest toe),
// divided by the head top's. DataError naming the role when a length is zero.
StatusOr<PlanarBody> PlanarBodyFromRig(const rig::RigDefinition& rig, const rig::BoneMap& map, const PlanarLimits& limits);

// One frame's input, image pixels (x right, y down).
struct PlanarFrame {
  SilhouetteMeasures measures;
  // Head, left hand, right hand, left foot, right foot (label order); empty when not labelled.
  std::array<std::optional<Eigen::Vector2d>, 5> points;
};

struct PlanarLimbState {
  TwoLinkPose pose;
  Eigen::Vector2d anchor = Eigen::Vector2d::Zero(), middle = Eigen::Vector2d::Zero(), tip = Eigen::Vector2d::Zero();
  bool held = false;   // no point this frame: the previous pose (or the rest) kept
  bool exact = false;  // the tip is on the point
  double error_px = 0; // |tip - point| when a point was there
};

// One frame's fitted body, image pixels (x right, y down).
struct PlanarBodyPose {
  Eigen::Vector2d hips = Eigen::Vector2d::Zero(), neck = Eigen::Vector2d::Zero(), head_top = Eigen::Vector2d::Zero();
  double torso_angle = 0;  // radians, the torso axis (hips to neck) from the image's up, clockwise
  std::array<PlanarLimbState, kNumLimbs> limbs;
};

// Frames in order; keeps the previous frame's limb poses. The subject's standing height in
// pixels is the median silhouette height of the first `height_frames` frames (a subject who
// starts standing), then fixed.
class PlanarBodyFitter {
 public:
  explicit PlanarBodyFitter(const PlanarBody& body, int height_frames = 10);
  // InvalidArgument naming the frame: non-finite measures, a zero height before any frame set
  // the scale.
  Status Fit(const PlanarFrame& frame, int index, PlanarBodyPose* out);
  double height_px() const { return height_px_; }

 private:
  PlanarBody body_;
  int height_frames_;
  std::vector<double> heights_, sorted_;
  double height_px_ = 0;
  std::array<std::optional<TwoLinkPose>, kNumLimbs> previous_;
};

}  // namespace geomocap::ik
