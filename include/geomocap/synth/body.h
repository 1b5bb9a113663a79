// A volumetric body made of capsules and spheres hung on the role joints of any skeleton.
//
// The thesis's synthetic sequences (2.3.4, 2.4.4, 3.5: dodge, barbecue, ballet) are perfectly
// segmented silhouettes of a 3D body whose extremities are known exactly. Capsules give both:
// their projection is a simple convex shape (render.h) and the end of each extremity (head top,
// fingertips, toe tips) is a point of the model. Radii are fractions of the standing height, so
// one set of proportions fits every skeleton once it is normalised (motions.h).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomocap/core/status.h"

namespace geomocap::synth {

// Points of the body in the world frame (metres, Y up, X toward the image right of the front
// camera, Z toward it), indexed like rig::BoneRole.
using RolePoints = std::array<Eigen::Vector3d, 22>;

// What each primitive is, so that the ground truth can leave a limb out (visibility) and draw
// label regions with the silhouette's own primitives.
enum class BodyPart : uint8_t {
  kHead, kNeck, kChest, kAbdomen, kPelvis,
  kLeftUpperArm, kLeftForearm, kLeftHand, kRightUpperArm, kRightForearm, kRightHand,
  kLeftThigh, kLeftShin, kLeftFoot, kRightThigh, kRightShin, kRightFoot,
  kSkirt,
};
inline constexpr int kNumBodyParts = 18;
inline constexpr uint32_t PartBit(BodyPart p) { return 1u << static_cast<uint32_t>(p); }

// The five labels of DESIGN.md, in the bit order of docs/GROUND_TRUTH.md's regions image.
enum class Label { kHead, kLeftHand, kRightHand, kLeftFoot, kRightFoot };
inline constexpr int kNumLabels = 5;
const char* LabelName(Label label);  // "head", "left_hand", ...

// The region of a label (the head sphere, the hand wrist->fingertips, the foot ankle->toe).
BodyPart RegionPart(Label label);
// The parts left out to decide whether a label is visible (GROUND_TRUTH.md): the head; the
// forearm and hand; the shin and foot.
uint32_t LimbParts(Label label);
// The parts left out to measure how far a label's tip stands from the rest of the body
// (FrameTruth::clearance_px): LimbParts, and the neck with the head, whose capsule reaches up
// into the head on some skeletons (CMU: the head top 4 % of the height from the neck, however
// upright the head).
uint32_t ProtrusionParts(Label label);

// A capsule with linearly varying radius (the convex hull of two spheres); a sphere when a == b.
struct Primitive {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // metres, world
  double radius_a = 0, radius_b = 0;                                         // metres
  BodyPart part = BodyPart::kChest;
};

enum class BodyShape {
  kAverage,  // adult proportions
  kThin,     // every radius but the head's x0.75
  kBroad,    // torso x1.35, limbs x1.2
  kChild,    // head x1.35, limbs shortened to 85 % about their root joint (motions.h applies it)
};
enum class Clothing {
  kTight,  // the body itself
  kLoose,  // sleeves and trousers widening toward the wrists and ankles (x1.8 at the cuff)
  kSkirt,  // loose sleeves and a skirt: a cone from the hips to below the knees
};

// "average", "thin", "broad", "child" / "tight", "loose", "skirt" (for options parsers).
const char* BodyShapeName(BodyShape shape);
const char* ClothingName(Clothing clothing);
bool ParseBodyShape(const std::string& name, BodyShape* shape);
bool ParseClothing(const std::string& name, Clothing* clothing);

struct BodyOptions {
  BodyShape shape = BodyShape::kAverage;
  Clothing clothing = Clothing::kTight;
  // Standing height of the subject, metres: the unit of every radius below. Default 1.75 m,
  // DESIGN.md's default subject height.
  double height_m = 1.75;
  // Extra scale on every radius (1 = the proportions documented in body.cc), > 0.
  double radius_scale = 1.0;

  // Ok, or InvalidArgument naming the field.
  Status Validate() const;
};

// Limb length factor of a shape (0.85 for kChild, else 1): applied to the skeleton by
// PrepareMotion, since the joints reported as ground truth must be those of the body drawn.
double LimbLengthFactor(BodyShape shape);

// The primitives of the body at `points` (world metres), in a fixed order: `out` is resized to
// the same count every call, so a reused vector allocates nothing after the first frame.
// Extremity capsules end exactly at the tip point (head top, hand tip, toe): their far sphere
// is pulled back by its radius.
void BuildBody(const RolePoints& points, const BodyOptions& options, std::vector<Primitive>* out);

// The extremity primitive of each label in BuildBody's output (an index into it).
int ExtremityPrimitive(Label label);

}  // namespace geomocap::synth
