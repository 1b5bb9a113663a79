#include "geomocap/synth/motions.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geomocap/rig/kinematics.h"

namespace geomocap::synth {
namespace {

using rig::BoneRole;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// Deterministic per-seed variations: SplitMix64, the same numbers on every platform.
class Variation {
 public:
  explicit Variation(uint64_t seed) : seed_(seed) {}
  // In [-1, 1]; 0 for seed 0 (the canonical motion).
  double Unit(uint64_t i) const {
    if (seed_ == 0) return 0;
    uint64_t z = seed_ * 0x9E3779B97F4A7C15ull + i * 0xBF58476D1CE4E5B9ull + 0x94D049BB133111EBull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) / static_cast<double>(1ull << 52) - 1.0;
  }
  double Amp(uint64_t i) const { return 1.0 + 0.15 * Unit(i); }
  double Phase(uint64_t i) const { return 0.3 * Unit(i + 1000); }

 private:
  uint64_t seed_;
};

double Smoothstep(double a, double b, double t) {
  const double x = std::clamp((t - a) / (b - a), 0.0, 1.0);
  return x * x * (3 - 2 * x);
}
double Wave(double freq_hz, double t, double phase = 0) { return std::sin(2 * kPi * freq_hz * t + phase); }
double Lerp(double a, double b, double t) { return a + (b - a) * t; }

// The joints the procedural motions drive, found once.
struct Ids {
  int hips, spine, chest, neck, head;
  int l_sh, l_el, l_wr, r_sh, r_el, r_wr;
  int l_hip, l_kn, l_an, l_toe, r_hip, r_kn, r_an, r_toe;
};

StatusOr<Ids> FindIds(const rig::Skeleton& s) {
  Ids ids{};
  struct Named { int* id; const char* name; };
  const Named all[] = {{&ids.hips, "hips"}, {&ids.spine, "spine"}, {&ids.chest, "chest"}, {&ids.neck, "neck"},
                       {&ids.head, "head"}, {&ids.l_sh, "left_shoulder"}, {&ids.l_el, "left_elbow"},
                       {&ids.l_wr, "left_wrist"}, {&ids.r_sh, "right_shoulder"}, {&ids.r_el, "right_elbow"},
                       {&ids.r_wr, "right_wrist"}, {&ids.l_hip, "left_hip"}, {&ids.l_kn, "left_knee"},
                       {&ids.l_an, "left_ankle"}, {&ids.l_toe, "left_toe"}, {&ids.r_hip, "right_hip"},
                       {&ids.r_kn, "right_knee"}, {&ids.r_an, "right_ankle"}, {&ids.r_toe, "right_toe"}};
  for (const Named& n : all) {
    *n.id = s.FindJoint(n.name);
    if (*n.id < 0) return NotFoundError(std::string("procedural motions need the vitruvian rig: no joint '") + n.name + "'");
  }
  return ids;
}

// Builds one pose from Euler angles in degrees (about the joint's X, Y, Z, composed in its
// rotation order), clamped to the rig's limits, then stands it on the floor.
class PoseBuilder {
 public:
  PoseBuilder(const rig::RigDefinition& rig, const Ids& ids)
      : rig_(rig), ids_(ids), world_(static_cast<size_t>(rig.skeleton.num_joints())) {}

  void Begin() {
    pose_ = rig::RestPose(rig_.skeleton);
    angles_.assign(static_cast<size_t>(rig_.skeleton.num_joints()), Eigen::Vector3d::Zero());
  }
  void Set(int joint, double x, double y, double z) { angles_[static_cast<size_t>(joint)] = {x, y, z}; }
  void Add(int joint, double x, double y, double z) { angles_[static_cast<size_t>(joint)] += Eigen::Vector3d(x, y, z); }

  // Root: yaw about Y (degrees), horizontal position and lift above the floor (rig units).
  rig::Pose Finish(double yaw_deg, double x, double z, double lift) {
    for (int j = 0; j < rig_.skeleton.num_joints(); ++j) {
      const auto& lim = rig_.limits[static_cast<size_t>(j)];
      const Eigen::Vector3d a = angles_[static_cast<size_t>(j)].cwiseMax(lim.min_deg).cwiseMin(lim.max_deg);
      pose_.local_rotations[static_cast<size_t>(j)] =
          rig::EulerToQuaternion(a * kDeg, rig_.skeleton.joints[static_cast<size_t>(j)].rotation_order);
    }
    pose_.local_rotations[0] =
        Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitY())) * pose_.local_rotations[0];
    pose_.root_translation = rig_.skeleton.joints[0].rest_offset;
    rig::ComputeWorldTransforms(rig_.skeleton, pose_, world_);
    // The lowest of the heels (ankle - ankle height) and toe tips touches the floor.
    const double rest_ankle = RestHeight(ids_.l_an), rest_toe = RestHeight(ids_.l_toe);
    double low = 1e9;
    for (int a : {ids_.l_an, ids_.r_an}) low = std::min(low, Y(a) - rest_ankle);
    for (int t : {ids_.l_toe, ids_.r_toe}) low = std::min(low, Y(t) - rest_toe);
    pose_.root_translation += Eigen::Vector3d(x, lift - low, z);
    return pose_;
  }

 private:
  double Y(int j) const { return world_[static_cast<size_t>(j)].translation().y(); }
  double RestHeight(int j) const {
    double y = 0;
    for (int k = j; k >= 0; k = rig_.skeleton.joints[static_cast<size_t>(k)].parent)
      y += rig_.skeleton.joints[static_cast<size_t>(k)].rest_offset.y();
    return y;
  }

  const rig::RigDefinition& rig_;
  const Ids& ids_;
  rig::Pose pose_;
  std::vector<Eigen::Vector3d> angles_;
  std::vector<Eigen::Isometry3d> world_;
};

// Angle conventions of the vitruvian rig (T-pose at rest, see rigs/README.md):
//  shoulder (ZYX): z raises the arm (left +, right -), y swings it forward (left -, right +),
//  x twists it; elbow y flexes (left -, right +); hip (ZXY): x < 0 flexes the thigh forward,
//  z > 0 abducts the left leg (right: z < 0); knee x > 0 flexes; ankle x > 0 points the toes;
//  spine / chest x > 0 bends forward, z > 0 leans to the subject's right.
struct Arms {
  double raise = -78, swing = 0, twist = 0, elbow = 12;  // "left" signs; mirrored for the right
};
void SetArm(PoseBuilder& b, int sh, int el, bool left, const Arms& a) {
  const double s = left ? 1 : -1;
  b.Set(sh, a.twist, -s * a.swing, s * a.raise);
  b.Set(el, 0, -s * a.elbow, 0);
}
struct Leg {
  double flex = 0, abduct = 3, knee = 4, ankle = 0;  // flex > 0 forward; abduct > 0 outward
};
void SetLeg(PoseBuilder& b, int hip, int knee, int ankle, bool left, const Leg& l) {
  b.Set(hip, -l.flex, 0, (left ? 1 : -1) * l.abduct);
  b.Set(knee, l.knee, 0, 0);
  b.Set(ankle, l.ankle, 0, 0);
}

using Frame = rig::Pose (*)(PoseBuilder&, const Ids&, const Variation&, double);

// Thesis 3.5.1 "dodge": fast athletic moves, ducking and side steps, guard up.
rig::Pose Dodge(PoseBuilder& b, const Ids& id, const Variation& v, double t) {
  b.Begin();
  const double duck = std::pow(std::max(0.0, Wave(0.33 * v.Amp(1), t, -0.6 + v.Phase(1))), 2);
  const double step = 0.5 + 0.5 * Wave(0.9 * v.Amp(2), t, v.Phase(2));
  const double x = 0.22 * v.Amp(3) * Wave(0.45, t, v.Phase(3)) + 0.05 * Wave(1.4, t);
  const double flex = 10 + 60 * duck, knee = 15 + 75 * duck;
  SetLeg(b, id.l_hip, id.l_kn, id.l_an, true, {flex, 4 + 14 * step, knee, flex - knee});
  SetLeg(b, id.r_hip, id.r_kn, id.r_an, false, {flex, 4 + 14 * (1 - step), knee, flex - knee});
  b.Set(id.spine, 8 + 22 * duck, 12 * Wave(0.6, t), -8 * Wave(0.45, t, v.Phase(3)));
  b.Set(id.chest, 4 + 18 * duck, 8 * Wave(0.6, t), -6 * Wave(0.45, t, v.Phase(3)));
  b.Set(id.neck, -20 * duck, 0, 4 * Wave(0.45, t, v.Phase(3)));
  const double jab_l = std::pow(std::max(0.0, Wave(0.7 * v.Amp(4), t, 1.0)), 4);
  const double jab_r = std::pow(std::max(0.0, Wave(0.55 * v.Amp(5), t, 2.5)), 4);
  SetArm(b, id.l_sh, id.l_el, true, {-35 + 40 * jab_l + 10 * Wave(1.1, t), 55 + 25 * jab_l, 0, 110 - 95 * jab_l});
  SetArm(b, id.r_sh, id.r_el, false, {-35 + 40 * jab_r + 10 * Wave(1.2, t, 1), 55 + 25 * jab_r, 0, 110 - 95 * jab_r});
  return b.Finish(15 * Wave(0.3, t, v.Phase(6)), x, 0, 0);
}

// Thesis 3.5 "ballet": arms open then rise, a retire on the toes, two turns (the camera comes
// closer: DefaultDistanceSchedule).
rig::Pose Ballet(PoseBuilder& b, const Ids& id, const Variation& v, double t) {
  b.Begin();
  const double up = Smoothstep(0.4, 1.4, t) * (1 - Smoothstep(5.0, 5.8, t));
  const double turn = Smoothstep(1.2, 5.2, t);
  Arms arm{Lerp(-60, 120, up), Lerp(20, 15, up), 0, Lerp(20, 35, up)};
  arm.raise *= v.Amp(1);
  SetArm(b, id.l_sh, id.l_el, true, arm);
  SetArm(b, id.r_sh, id.r_el, false, arm);
  SetLeg(b, id.l_hip, id.l_kn, id.l_an, true, {0, 2, 2, 40 * up});
  SetLeg(b, id.r_hip, id.r_kn, id.r_an, false, {70 * up * v.Amp(2), 3 + 37 * up, 4 + 116 * up, 35 * up});
  b.Set(id.spine, -3 * up, 0, 0);
  b.Set(id.neck, -5 * up, 0, 0);
  return b.Finish(720 * turn, 0, 0, 0);
}

// "wave": the right hand waves above the shoulder, the weight shifts from foot to foot.
rig::Pose WaveMotion(PoseBuilder& b, const Ids& id, const Variation& v, double t) {
  b.Begin();
  const double up = Smoothstep(0.2, 0.9, t) * (1 - Smoothstep(3.3, 3.9, t));
  SetArm(b, id.l_sh, id.l_el, true, {-78 + 3 * Wave(0.5, t), 5 * Wave(0.5, t), 0, 12});
  const double wave = 25 * v.Amp(1) * Wave(1.8 * v.Amp(2), t, v.Phase(2));
  SetArm(b, id.r_sh, id.r_el, false, {Lerp(-78, 25, up), 10 * up, Lerp(0, -90, up), Lerp(12, 95 + wave, up)});
  const double shift = 4 * Wave(0.35, t, v.Phase(3));
  SetLeg(b, id.l_hip, id.l_kn, id.l_an, true, {0, 3 + shift, 4, 0});
  SetLeg(b, id.r_hip, id.r_kn, id.r_an, false, {0, 3 - shift, 4, 0});
  b.Set(id.spine, 0, 0, -shift);
  b.Set(id.head, 0, 0, 6 * up);
  return b.Finish(0, -0.02 * shift, 0, 0);
}

// "jumping_jacks": arms from the sides to overhead and legs apart, a hop at each change.
rig::Pose JumpingJacks(PoseBuilder& b, const Ids& id, const Variation& v, double t) {
  b.Begin();
  const double f = 0.9 * v.Amp(1);
  const double open = 0.5 - 0.5 * std::cos(2 * kPi * f * t);
  const double air = std::pow(std::sin(2 * kPi * f * t), 2);
  SetArm(b, id.l_sh, id.l_el, true, {-78 + 150 * open, 0, 0, 12 + 10 * open});
  SetArm(b, id.r_sh, id.r_el, false, {-78 + 150 * open, 0, 0, 12 + 10 * open});
  const double land = 20 * (1 - air) * open;
  SetLeg(b, id.l_hip, id.l_kn, id.l_an, true, {land / 2, 3 + 20 * open * v.Amp(2), 4 + land, 10 * air});
  SetLeg(b, id.r_hip, id.r_kn, id.r_an, false, {land / 2, 3 + 20 * open * v.Amp(2), 4 + land, 10 * air});
  return b.Finish(0, 0, 0, 0.05 * air);
}

// "walk": a gait cycle across the frame (toward the image right of the front camera, the
// subject seen from their right side).
rig::Pose Walk(PoseBuilder& b, const Ids& id, const Variation& v, double t) {
  b.Begin();
  const double cadence = 0.9 * v.Amp(1);  // strides per second
  const double ph = 2 * kPi * cadence * t + v.Phase(1);
  const double s = std::sin(ph), c = std::cos(ph);
  const double swing_l = std::pow(std::max(0.0, c), 2), swing_r = std::pow(std::max(0.0, -c), 2);
  SetLeg(b, id.l_hip, id.l_kn, id.l_an, true, {5 + 22 * s + 10 * swing_l, 2, 6 + 55 * swing_l, -5 * s});
  SetLeg(b, id.r_hip, id.r_kn, id.r_an, false, {5 - 22 * s + 10 * swing_r, 2, 6 + 55 * swing_r, 5 * s});
  SetArm(b, id.l_sh, id.l_el, true, {-78, -20 * s * v.Amp(2), 0, 15 + 10 * std::max(0.0, -s)});
  SetArm(b, id.r_sh, id.r_el, false, {-78, 20 * s * v.Amp(2), 0, 15 + 10 * std::max(0.0, s)});
  b.Set(id.spine, 4, 6 * s, 0);
  b.Set(id.chest, 0, -8 * s, 0);
  const double speed = 0.6 * v.Amp(3);  // body heights per second
  return b.Finish(90, -1.2 + speed * t, 0, 0);
}

// "wheelchair" (thesis 3.5 profile): seated, pushing the wheels, then one arm and both raised.
rig::Pose Wheelchair(PoseBuilder& b, const Ids& id, const Variation& v, double t) {
  b.Begin();
  SetLeg(b, id.l_hip, id.l_kn, id.l_an, true, {90, 6, 90, 0});
  SetLeg(b, id.r_hip, id.r_kn, id.r_an, false, {90, 6, 90, 0});
  const double push = (1 - Smoothstep(2.6, 3.2, t)) * Wave(0.8 * v.Amp(1), t, v.Phase(1));
  const double lift_r = Smoothstep(3.0, 3.8, t) * (1 - Smoothstep(4.6, 5.2, t));
  const double lift_both = Smoothstep(4.6, 5.4, t);
  Arms l{-72 + 150 * lift_both, 25 * push, 0, 30 + 20 * push};
  Arms r{-72 + 150 * std::max(lift_r, lift_both), 25 * push, 0, 30 + 20 * push};
  SetArm(b, id.l_sh, id.l_el, true, l);
  SetArm(b, id.r_sh, id.r_el, false, r);
  b.Set(id.spine, 6 + 8 * std::max(0.0, push), 0, 0);
  b.Set(id.chest, 4, 0, -6 * lift_r);
  return b.Finish(0, 0, 0, 0);
}

struct MotionEntry { const char* name; Frame frame; double seconds; };
constexpr MotionEntry kMotions[] = {
    {"dodge", Dodge, 6}, {"ballet", Ballet, 6}, {"wave", WaveMotion, 4},
    {"jumping_jacks", JumpingJacks, 4}, {"walk", Walk, 4}, {"wheelchair", Wheelchair, 6},
};

const MotionEntry* Find(const std::string& name) {
  for (const MotionEntry& m : kMotions)
    if (name == m.name) return &m;
  return nullptr;
}

// Length of the bone ending at joint j (its offset), in the pose's translations if any.
double BoneLength(const rig::Skeleton& s, const rig::Pose& pose, int j) {
  const bool has = pose.local_translations.size() == s.joints.size();
  return (has ? pose.local_translations[static_cast<size_t>(j)] : s.joints[static_cast<size_t>(j)].rest_offset).norm();
}

// Sum of bone lengths from `from` up to (not including) `until`'s own offset.
double ChainLength(const rig::Skeleton& s, const rig::Pose& pose, int from, int until) {
  double len = 0;
  for (int j = from; j >= 0 && j != until; j = s.joints[static_cast<size_t>(j)].parent) len += BoneLength(s, pose, j);
  return len;
}

double PointChain(const rig::Skeleton& s, const rig::Pose& pose, const rig::ResolvedBonePoint& p, int until) {
  const double end = p.end_site ? s.joints[static_cast<size_t>(p.joint)].end_site->norm() : 0.0;
  return end + ChainLength(s, pose, p.joint, until);
}

bool IsStrictDescendant(const rig::Skeleton& s, int j, int ancestor) {
  for (int k = s.joints[static_cast<size_t>(j)].parent; k >= 0; k = s.joints[static_cast<size_t>(k)].parent)
    if (k == ancestor) return true;
  return false;
}

}  // namespace

const std::vector<std::string>& ProceduralMotionNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> n;
    for (const MotionEntry& m : kMotions) n.emplace_back(m.name);
    return n;
  }();
  return kNames;
}

int DefaultFrames(const std::string& motion, double frame_rate_hz) {
  const MotionEntry* m = Find(motion);
  return static_cast<int>(std::lround((m ? m->seconds : 5.0) * frame_rate_hz));
}

void DefaultDistanceSchedule(const std::string& motion, double* start, double* end) {
  *start = 1.0;
  *end = motion == "ballet" ? 0.6 : 1.0;
}

StatusOr<rig::Clip> MakeProceduralMotion(const std::string& name, const rig::RigDefinition& rig,
                                         const MotionOptions& options) {
  const MotionEntry* m = Find(name);
  if (!m) return InvalidArgumentError("motion '" + name + "': unknown (dodge, ballet, wave, jumping_jacks, walk, wheelchair)");
  if (!(options.frame_rate_hz > 0 && options.frame_rate_hz <= 1000))
    return InvalidArgumentError("motion.frame_rate_hz must be in (0, 1000]");
  if (options.num_frames < 0 || options.num_frames > 1000000)
    return InvalidArgumentError("motion.num_frames must be in [0, 1000000]");
  if (rig.limits.size() != rig.skeleton.joints.size())
    return InvalidArgumentError("rig '" + rig.name + "': limits and joints differ in count");
  GEOMOCAP_ASSIGN_OR_RETURN(const Ids ids, FindIds(rig.skeleton));
  const int n = options.num_frames > 0 ? options.num_frames : DefaultFrames(name, options.frame_rate_hz);
  rig::Clip clip;
  clip.skeleton = rig.skeleton;
  clip.frame_time_s = 1.0 / options.frame_rate_hz;
  clip.poses.reserve(static_cast<size_t>(n));
  PoseBuilder builder(rig, ids);
  const Variation variation(options.seed);
  for (int k = 0; k < n; ++k) clip.poses.push_back(m->frame(builder, ids, variation, k * clip.frame_time_s));
  return clip;
}

namespace {

constexpr double kHeadTopFraction = 0.13, kHandFraction = 0.10, kBodyFactor = 1.075;

// Length of the segment from `base`'s joint to the tip point, when the tip hangs below it.
double TipLength(const rig::Skeleton& s, const rig::Pose& pose, const rig::ResolvedBonePoint& tip, int base) {
  const double to_base = ChainLength(s, pose, base, -2);
  const double to_tip = PointChain(s, pose, tip, -2);
  return to_tip - to_base;
}

bool HeadTopMissing(const rig::Skeleton& s, const rig::Pose& pose, const rig::ResolvedBoneMap& map, double upper_to_head,
                    double leg) {
  const double top = TipLength(s, pose, map[static_cast<size_t>(BoneRole::kHeadTop)],
                               map[static_cast<size_t>(BoneRole::kHead)].joint);
  return top < 0.3 * kHeadTopFraction * kBodyFactor * (upper_to_head + leg);
}

}  // namespace

double MeasureHeight(const rig::Skeleton& s, const rig::Pose& pose, const rig::ResolvedBoneMap& map) {
  const int hips = map[static_cast<size_t>(BoneRole::kHips)].joint;
  const int hip = map[static_cast<size_t>(BoneRole::kLeftHip)].joint;
  const double leg = PointChain(s, pose, map[static_cast<size_t>(BoneRole::kLeftAnkle)], hip);
  const double to_head = ChainLength(s, pose, map[static_cast<size_t>(BoneRole::kHead)].joint, hips);
  if (HeadTopMissing(s, pose, map, to_head, leg)) return kBodyFactor * (to_head + leg) / (1 - kBodyFactor * kHeadTopFraction);
  const double upper = PointChain(s, pose, map[static_cast<size_t>(BoneRole::kHeadTop)], hips);
  return kBodyFactor * (upper + leg);
}

StatusOr<PreparedMotion> PrepareMotion(rig::Clip clip, const rig::BoneMap& map, const PrepareOptions& options) {
  if (clip.poses.empty()) return InvalidArgumentError("motion: the clip has no poses");
  if (!(options.height_m > 0.1 && options.height_m < 5)) return InvalidArgumentError("height_m must be in (0.1, 5) metres");
  if (!(options.limb_length_factor > 0.3 && options.limb_length_factor <= 2))
    return InvalidArgumentError("limb_length_factor must be in (0.3, 2]");
  GEOMOCAP_RETURN_IF_ERROR(clip.Validate());
  PreparedMotion out;
  GEOMOCAP_ASSIGN_OR_RETURN(out.map, ResolveBoneMap(map, clip.skeleton));
  out.measured_height = MeasureHeight(clip.skeleton, clip.poses[0], out.map);
  if (!(out.measured_height > 1e-9)) return DataError("motion: the skeleton measures no height along its bones");
  out.height_m = options.height_m;
  {
    const rig::Skeleton& s = clip.skeleton;
    const rig::Pose& p0 = clip.poses[0];
    const int hips = out.map[static_cast<size_t>(BoneRole::kHips)].joint;
    const int hip = out.map[static_cast<size_t>(BoneRole::kLeftHip)].joint;
    const double leg = PointChain(s, p0, out.map[static_cast<size_t>(BoneRole::kLeftAnkle)], hip);
    const double to_head = ChainLength(s, p0, out.map[static_cast<size_t>(BoneRole::kHead)].joint, hips);
    if (HeadTopMissing(s, p0, out.map, to_head, leg)) out.head_top_extension_m = kHeadTopFraction * options.height_m;
    const BoneRole tips[2] = {BoneRole::kLeftHandTip, BoneRole::kRightHandTip};
    const BoneRole wrists[2] = {BoneRole::kLeftWrist, BoneRole::kRightWrist};
    for (int side = 0; side < 2; ++side) {
      const double len = TipLength(s, p0, out.map[static_cast<size_t>(tips[side])],
                                   out.map[static_cast<size_t>(wrists[side])].joint);
      if (len < 0.3 * kHandFraction * out.measured_height) out.hand_tip_extension_m[side] = kHandFraction * options.height_m;
    }
  }

  // Child proportions: shorter limbs about the shoulders and hips.
  if (options.limb_length_factor != 1.0) {
    const int roots[] = {out.map[static_cast<size_t>(BoneRole::kLeftShoulder)].joint,
                         out.map[static_cast<size_t>(BoneRole::kRightShoulder)].joint,
                         out.map[static_cast<size_t>(BoneRole::kLeftHip)].joint,
                         out.map[static_cast<size_t>(BoneRole::kRightHip)].joint};
    for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
      bool limb = false;
      for (int r : roots) limb |= IsStrictDescendant(clip.skeleton, j, r);
      const bool limb_root_end_site = std::find(std::begin(roots), std::end(roots), j) != std::end(roots);
      rig::Joint& joint = clip.skeleton.joints[static_cast<size_t>(j)];
      if (limb || limb_root_end_site) {
        if (joint.end_site) *joint.end_site *= options.limb_length_factor;
      }
      if (!limb) continue;
      joint.rest_offset *= options.limb_length_factor;
      for (rig::Pose& p : clip.poses)
        if (!p.local_translations.empty()) p.local_translations[static_cast<size_t>(j)] *= options.limb_length_factor;
    }
  }

  // File axes -> world: the map's up becomes +Y, its forward +Z.
  const Eigen::Vector3d left = map.up.cross(map.forward);
  Eigen::Matrix3d axes;
  axes.row(0) = left.transpose();
  axes.row(1) = map.up.transpose();
  axes.row(2) = map.forward.transpose();
  const double scale = options.height_m / out.measured_height;
  out.clip = std::move(clip);
  out.file_to_world = Eigen::Affine3d::Identity();
  out.file_to_world.linear() = scale * axes;

  SubjectContext ctx;
  SubjectFrame first;
  SubjectAt(out, 0.0, &ctx, &first);
  if (options.facing == Facing::kFrontCamera) {
    const Eigen::Vector3d l = first.roles[static_cast<size_t>(BoneRole::kLeftHip)] -
                              first.roles[static_cast<size_t>(BoneRole::kRightHip)];
    const double yaw = std::atan2(l.z(), l.x());  // turning by +yaw about Y brings it onto +X
    if (std::hypot(l.x(), l.z()) > 1e-9) {
      out.file_to_world.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                   out.file_to_world.linear();
    }
    SubjectAt(out, 0.0, &ctx, &first);
    const Eigen::Vector3d hips = first.roles[static_cast<size_t>(BoneRole::kHips)];
    out.file_to_world.translation() -= Eigen::Vector3d(hips.x(), 0, hips.z());
  }
  // On the floor: the lowest heel (ankle - 4 % of the height) or toe tip (- 1 %) at y = 0.
  SubjectAt(out, 0.0, &ctx, &first);
  double low = 1e300;
  for (BoneRole r : {BoneRole::kLeftAnkle, BoneRole::kRightAnkle})
    low = std::min(low, first.roles[static_cast<size_t>(r)].y() - 0.04 * options.height_m);
  for (BoneRole r : {BoneRole::kLeftToe, BoneRole::kRightToe})
    low = std::min(low, first.roles[static_cast<size_t>(r)].y() - 0.01 * options.height_m);
  out.file_to_world.translation().y() -= low;
  return out;
}

void SubjectAt(const PreparedMotion& motion, double time_s, SubjectContext* ctx, SubjectFrame* out) {
  const rig::Skeleton& s = motion.clip.skeleton;
  const size_t n = static_cast<size_t>(s.num_joints());
  if (ctx->world.size() != n) ctx->world.resize(n);
  rig::SampleClip(motion.clip, time_s, &ctx->pose);
  rig::ComputeWorldTransforms(s, ctx->pose, ctx->world);
  out->joints.resize(n);
  for (size_t j = 0; j < n; ++j) out->joints[j] = motion.file_to_world * ctx->world[j].translation();
  for (size_t r = 0; r < out->roles.size(); ++r) {
    const rig::ResolvedBonePoint& p = motion.map[r];
    const Eigen::Isometry3d& w = ctx->world[static_cast<size_t>(p.joint)];
    const Eigen::Vector3d local = p.end_site ? *s.joints[static_cast<size_t>(p.joint)].end_site : Eigen::Vector3d::Zero();
    out->roles[r] = motion.file_to_world * (w * local);
  }
  // Tips the file lacks, beyond their joint along the bone leading into it.
  const auto extend = [out](BoneRole tip, BoneRole joint, BoneRole before, double length) {
    if (length <= 0) return;
    const Eigen::Vector3d& a = out->roles[static_cast<size_t>(before)];
    const Eigen::Vector3d& b = out->roles[static_cast<size_t>(joint)];
    const Eigen::Vector3d d = (b - a).norm() > 1e-12 ? Eigen::Vector3d((b - a).normalized()) : Eigen::Vector3d::UnitY();
    out->roles[static_cast<size_t>(tip)] = b + length * d;
  };
  extend(BoneRole::kHeadTop, BoneRole::kHead, BoneRole::kNeck, motion.head_top_extension_m);
  extend(BoneRole::kLeftHandTip, BoneRole::kLeftWrist, BoneRole::kLeftElbow, motion.hand_tip_extension_m[0]);
  extend(BoneRole::kRightHandTip, BoneRole::kRightWrist, BoneRole::kRightElbow, motion.hand_tip_extension_m[1]);
}

}  // namespace geomocap::synth
