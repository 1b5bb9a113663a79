#include "geomocap/synth/body.h"

#include <cmath>

#include "geomocap/rig/rig_json.h"

namespace geomocap::synth {
namespace {

using rig::BoneRole;

// Proportions, fractions of the standing height: an average adult (Drillis & Contini segment
// girths, rounded) whose silhouette widths match the stick figure's.
constexpr double kHeadRadius = 0.062, kNeckRadius = 0.028;
constexpr double kChestBarRadius = 0.055, kUpperChestRadius = 0.065, kAbdomenRadius = 0.072, kPelvisRadius = 0.06;
constexpr double kUpperArmRadius[2] = {0.032, 0.028}, kForearmRadius[2] = {0.027, 0.022}, kHandRadius[2] = {0.022, 0.02};
constexpr double kThighRadius[2] = {0.055, 0.042}, kShinRadius[2] = {0.04, 0.028}, kFootRadius[2] = {0.03, 0.025};
constexpr double kCuffFlare = 1.8;                            // loose sleeves and trousers at the cuff
constexpr double kSkirtRadius[2] = {0.09, 0.19}, kSkirtReach = 1.15;  // of the hips -> knees distance

// BuildBody's order; ExtremityPrimitive indexes it.
enum Index {
  kIHead, kINeck, kIChestBar, kIUpperChest, kIAbdomen, kIPelvis,
  kILUpperArm, kILForearm, kILHand, kIRUpperArm, kIRForearm, kIRHand,
  kILThigh, kILShin, kILFoot, kIRThigh, kIRShin, kIRFoot, kISkirt,
};

const Eigen::Vector3d& P(const RolePoints& p, BoneRole r) { return p[static_cast<size_t>(r)]; }

// A capsule from `a` whose far end sphere touches `tip`.
Primitive Extremity(const Eigen::Vector3d& a, const Eigen::Vector3d& tip, double ra, double rb, BodyPart part) {
  const Eigen::Vector3d d = tip - a;
  const double len = d.norm();
  Primitive p{a, len > rb ? Eigen::Vector3d(tip - d * (rb / len)) : a, ra, rb, part};
  return p;
}

}  // namespace

const char* LabelName(Label label) {
  static constexpr const char* kNames[] = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};
  return kNames[static_cast<int>(label)];
}

BodyPart RegionPart(Label label) {
  switch (label) {
    case Label::kHead: return BodyPart::kHead;
    case Label::kLeftHand: return BodyPart::kLeftHand;
    case Label::kRightHand: return BodyPart::kRightHand;
    case Label::kLeftFoot: return BodyPart::kLeftFoot;
    case Label::kRightFoot: return BodyPart::kRightFoot;
  }
  return BodyPart::kHead;
}

uint32_t LimbParts(Label label) {
  switch (label) {
    case Label::kHead: return PartBit(BodyPart::kHead);
    case Label::kLeftHand: return PartBit(BodyPart::kLeftForearm) | PartBit(BodyPart::kLeftHand);
    case Label::kRightHand: return PartBit(BodyPart::kRightForearm) | PartBit(BodyPart::kRightHand);
    case Label::kLeftFoot: return PartBit(BodyPart::kLeftShin) | PartBit(BodyPart::kLeftFoot);
    case Label::kRightFoot: return PartBit(BodyPart::kRightShin) | PartBit(BodyPart::kRightFoot);
  }
  return 0;
}

uint32_t ProtrusionParts(Label label) {
  return label == Label::kHead ? LimbParts(label) | PartBit(BodyPart::kNeck) : LimbParts(label);
}

int ExtremityPrimitive(Label label) {
  switch (label) {
    case Label::kHead: return kIHead;
    case Label::kLeftHand: return kILHand;
    case Label::kRightHand: return kIRHand;
    case Label::kLeftFoot: return kILFoot;
    case Label::kRightFoot: return kIRFoot;
  }
  return kIHead;
}

const char* BodyShapeName(BodyShape shape) {
  switch (shape) {
    case BodyShape::kAverage: return "average";
    case BodyShape::kThin: return "thin";
    case BodyShape::kBroad: return "broad";
    case BodyShape::kChild: return "child";
  }
  return "average";
}

const char* ClothingName(Clothing clothing) {
  switch (clothing) {
    case Clothing::kTight: return "tight";
    case Clothing::kLoose: return "loose";
    case Clothing::kSkirt: return "skirt";
  }
  return "tight";
}

bool ParseBodyShape(const std::string& name, BodyShape* shape) {
  for (BodyShape s : {BodyShape::kAverage, BodyShape::kThin, BodyShape::kBroad, BodyShape::kChild}) {
    if (name == BodyShapeName(s)) {
      *shape = s;
      return true;
    }
  }
  return false;
}

bool ParseClothing(const std::string& name, Clothing* clothing) {
  for (Clothing c : {Clothing::kTight, Clothing::kLoose, Clothing::kSkirt}) {
    if (name == ClothingName(c)) {
      *clothing = c;
      return true;
    }
  }
  return false;
}

Status BodyOptions::Validate() const {
  if (!(height_m > 0.1 && height_m < 5)) return InvalidArgumentError("body.height_m must be in (0.1, 5) metres");
  if (!(radius_scale > 0 && radius_scale < 5)) return InvalidArgumentError("body.radius_scale must be in (0, 5)");
  return Status::Ok();
}

double LimbLengthFactor(BodyShape shape) { return shape == BodyShape::kChild ? 0.85 : 1.0; }

void BuildBody(const RolePoints& p, const BodyOptions& o, std::vector<Primitive>* out) {
  const double h = o.height_m * o.radius_scale;
  double torso = h, limb = h, head = h * kHeadRadius;
  switch (o.shape) {
    case BodyShape::kAverage: break;
    case BodyShape::kThin: torso *= 0.75; limb *= 0.75; break;
    case BodyShape::kBroad: torso *= 1.35; limb *= 1.2; break;
    case BodyShape::kChild: head *= 1.35; break;
  }
  const bool loose = o.clothing != Clothing::kTight;
  const double cuff = loose ? kCuffFlare : 1.0;
  out->resize(o.clothing == Clothing::kSkirt ? kISkirt + 1 : kISkirt);
  auto& b = *out;

  // The head sphere touches the head top; the tiny axis toward the neck gives its 2D tip a
  // direction (render.h: ProjectedTips).
  const Eigen::Vector3d up = P(p, BoneRole::kHeadTop) - P(p, BoneRole::kHead);
  const Eigen::Vector3d dir = up.norm() > 1e-9 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d centre = P(p, BoneRole::kHeadTop) - head * dir;
  b[kIHead] = {centre - 1e-3 * head * dir, centre, head, head, BodyPart::kHead};
  b[kINeck] = {P(p, BoneRole::kNeck), P(p, BoneRole::kHead), kNeckRadius * torso, kNeckRadius * torso, BodyPart::kNeck};

  const Eigen::Vector3d& chest = P(p, BoneRole::kChest);
  const Eigen::Vector3d shoulders = 0.5 * (P(p, BoneRole::kLeftShoulder) + P(p, BoneRole::kRightShoulder));
  const Eigen::Vector3d l_sh = shoulders + 0.75 * (P(p, BoneRole::kLeftShoulder) - shoulders);
  const Eigen::Vector3d r_sh = shoulders + 0.75 * (P(p, BoneRole::kRightShoulder) - shoulders);
  const Eigen::Vector3d drop = 0.25 * (chest - shoulders);  // the bar sits a little below the joints
  b[kIChestBar] = {l_sh + drop, r_sh + drop, kChestBarRadius * torso, kChestBarRadius * torso, BodyPart::kChest};
  b[kIUpperChest] = {chest, 0.5 * (shoulders + P(p, BoneRole::kNeck)), kUpperChestRadius * torso,
                     kUpperChestRadius * torso, BodyPart::kChest};
  const Eigen::Vector3d pelvis = 0.5 * (P(p, BoneRole::kLeftHip) + P(p, BoneRole::kRightHip));
  b[kIAbdomen] = {pelvis, chest, kAbdomenRadius * torso, kAbdomenRadius * torso, BodyPart::kAbdomen};
  b[kIPelvis] = {P(p, BoneRole::kLeftHip), P(p, BoneRole::kRightHip), kPelvisRadius * torso, kPelvisRadius * torso,
                 BodyPart::kPelvis};

  struct Arm { BoneRole sh, el, wr, tip; BodyPart upper, fore, hand; int i; };
  for (const Arm& a : {Arm{BoneRole::kLeftShoulder, BoneRole::kLeftElbow, BoneRole::kLeftWrist, BoneRole::kLeftHandTip,
                           BodyPart::kLeftUpperArm, BodyPart::kLeftForearm, BodyPart::kLeftHand, kILUpperArm},
                       Arm{BoneRole::kRightShoulder, BoneRole::kRightElbow, BoneRole::kRightWrist,
                           BoneRole::kRightHandTip, BodyPart::kRightUpperArm, BodyPart::kRightForearm,
                           BodyPart::kRightHand, kIRUpperArm}}) {
    b[static_cast<size_t>(a.i)] = {P(p, a.sh), P(p, a.el), kUpperArmRadius[0] * limb, kUpperArmRadius[1] * limb * (loose ? 1.2 : 1.0), a.upper};
    b[static_cast<size_t>(a.i + 1)] = {P(p, a.el), P(p, a.wr), kForearmRadius[0] * limb * (loose ? 1.3 : 1.0), kForearmRadius[1] * limb * cuff, a.fore};
    b[static_cast<size_t>(a.i + 2)] = Extremity(P(p, a.wr), P(p, a.tip), kHandRadius[0] * limb, kHandRadius[1] * limb, a.hand);
  }
  struct Leg { BoneRole hip, knee, ankle, toe; BodyPart thigh, shin, foot; int i; };
  for (const Leg& l : {Leg{BoneRole::kLeftHip, BoneRole::kLeftKnee, BoneRole::kLeftAnkle, BoneRole::kLeftToe,
                           BodyPart::kLeftThigh, BodyPart::kLeftShin, BodyPart::kLeftFoot, kILThigh},
                       Leg{BoneRole::kRightHip, BoneRole::kRightKnee, BoneRole::kRightAnkle, BoneRole::kRightToe,
                           BodyPart::kRightThigh, BodyPart::kRightShin, BodyPart::kRightFoot, kIRThigh}}) {
    b[static_cast<size_t>(l.i)] = {P(p, l.hip), P(p, l.knee), kThighRadius[0] * limb, kThighRadius[1] * limb * (loose ? 1.25 : 1.0), l.thigh};
    b[static_cast<size_t>(l.i + 1)] = {P(p, l.knee), P(p, l.ankle), kShinRadius[0] * limb * (loose ? 1.15 : 1.0), kShinRadius[1] * limb * cuff, l.shin};
    b[static_cast<size_t>(l.i + 2)] = Extremity(P(p, l.ankle), P(p, l.toe), kFootRadius[0] * limb, kFootRadius[1] * limb, l.foot);
  }
  if (o.clothing == Clothing::kSkirt) {
    const Eigen::Vector3d knees = 0.5 * (P(p, BoneRole::kLeftKnee) + P(p, BoneRole::kRightKnee));
    b[kISkirt] = {pelvis, pelvis + kSkirtReach * (knees - pelvis), kSkirtRadius[0] * torso, kSkirtRadius[1] * torso,
                  BodyPart::kSkirt};
  }
}

}  // namespace geomocap::synth
