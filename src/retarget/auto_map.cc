#include <algorithm>
#include <cctype>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::retarget {
namespace {

using R = rig::BoneRole;

enum class Side { kNone, kLeft, kRight };
// kPelvisSide: a side's hip joint above the thigh (CMU's LHipJoint), as a clavicle is above the arm.
enum class Part { kNone, kHips, kSpine, kNeck, kHead, kHeadTop, kClavicle, kUpperArm, kForearm, kHand, kPelvisSide, kThigh, kShin, kFoot, kToe, kArm, kLeg };

// "mixamorig:LeftUpLeg" -> left up leg; "UpperArm.L" -> upper arm l; "lhumerus" -> lhumerus.
std::vector<std::string> Tokens(const std::string& name) {
  const std::string base = name.substr(name.find_last_of(':') == std::string::npos ? 0 : name.find_last_of(':') + 1);
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (size_t i = 0; i < base.size(); ++i) {
    const char c = base[i];
    if (!std::isalnum(static_cast<unsigned char>(c))) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const char p = base[i - 1];
      const bool lower_to_upper = std::islower(static_cast<unsigned char>(p)) && std::isupper(static_cast<unsigned char>(c));
      const bool acronym_end = std::isupper(static_cast<unsigned char>(p)) && std::isupper(static_cast<unsigned char>(c)) && i + 1 < base.size() &&
                               std::islower(static_cast<unsigned char>(base[i + 1]));
      const bool digit_edge = std::isdigit(static_cast<unsigned char>(p)) != std::isdigit(static_cast<unsigned char>(c));
      if (lower_to_upper || acronym_end || digit_edge) flush();
    }
    cur += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  flush();
  return out;
}

bool Has(const std::vector<std::string>& t, const char* w) { return std::find(t.begin(), t.end(), w) != t.end(); }

struct Guess {
  Side side = Side::kNone;
  Part part = Part::kNone;
  bool middle = false;  // a middle finger: the hand tip's chain
};

Guess Classify(const std::string& name) {
  std::vector<std::string> t = Tokens(name);
  Guess g;
  // Side: its own token, or CMU's l/r glued to a part word.
  static const char* kGlued[] = {"humerus", "radius", "wrist", "hand", "femur", "tibia", "foot", "toes", "clavicle", "fingers", "thumb", "upperarm", "forearm", "thigh", "shin", "calf"};
  for (std::string& w : t) {
    if (w == "left" || w == "l") g.side = Side::kLeft;
    if (w == "right" || w == "r") g.side = Side::kRight;
    if (w.size() > 1 && (w[0] == 'l' || w[0] == 'r')) {
      for (const char* part : kGlued) {
        if (w.substr(1) == part) {
          g.side = w[0] == 'l' ? Side::kLeft : Side::kRight;
          w = part;
        }
      }
    }
  }
  g.middle = Has(t, "middle") || Has(t, "middle1") || Has(t, "fingers");
  const bool up = Has(t, "up") || Has(t, "upper"), low = Has(t, "low") || Has(t, "lower") || Has(t, "fore");
  if (Has(t, "finger") || Has(t, "fingers") || Has(t, "thumb") || Has(t, "index") || Has(t, "middle") || Has(t, "ring") || Has(t, "pinky") ||
      Has(t, "little") || Has(t, "palm") || Has(t, "proximal") || Has(t, "intermediate") || Has(t, "distal")) {
    return g;  // part of a hand: reached as the hand tip's chain, never a role of its own
  }
  if (Has(t, "end") || Has(t, "top") || Has(t, "headtop") || Has(t, "site")) {
    g.part = Has(t, "head") || Has(t, "headtop") ? Part::kHeadTop : Part::kNone;
    return g;
  }
  if (Has(t, "hips") || Has(t, "pelvis") || (Has(t, "hip") && g.side == Side::kNone)) g.part = Part::kHips;
  else if (Has(t, "spine") || Has(t, "abdomen") || Has(t, "chest") || Has(t, "torso") || Has(t, "waist") || Has(t, "lowerback") || Has(t, "upperback") || Has(t, "thorax")) g.part = Part::kSpine;
  else if (Has(t, "neck")) g.part = Part::kNeck;
  else if (Has(t, "head")) g.part = Part::kHead;
  else if (Has(t, "clavicle") || Has(t, "collar") || Has(t, "shoulder")) g.part = Part::kClavicle;
  else if (Has(t, "forearm") || Has(t, "radius") || Has(t, "elbow") || (Has(t, "arm") && low)) g.part = Part::kForearm;
  else if (Has(t, "upperarm") || Has(t, "humerus") || (Has(t, "arm") && up)) g.part = Part::kUpperArm;
  else if (Has(t, "hand") || Has(t, "wrist")) g.part = Part::kHand;
  else if (Has(t, "arm")) g.part = Part::kArm;
  else if (Has(t, "upleg") || Has(t, "thigh") || Has(t, "femur") || Has(t, "upperleg") || (Has(t, "leg") && up)) g.part = Part::kThigh;
  else if (Has(t, "hip") && g.side != Side::kNone) g.part = Has(t, "joint") ? Part::kPelvisSide : Part::kThigh;
  else if (Has(t, "shin") || Has(t, "calf") || Has(t, "tibia") || Has(t, "knee") || Has(t, "lowerleg") || (Has(t, "leg") && low)) g.part = Part::kShin;
  else if (Has(t, "foot") || Has(t, "ankle")) g.part = Part::kFoot;
  else if (Has(t, "toe") || Has(t, "toes") || Has(t, "toebase") || Has(t, "ball")) g.part = Part::kToe;
  else if (Has(t, "leg")) g.part = Part::kLeg;
  return g;
}

}  // namespace

StatusOr<rig::BoneMap> AutoBoneMap(const rig::Skeleton& s) {
  const int n = s.num_joints();
  std::vector<Guess> g(static_cast<size_t>(n));
  std::vector<std::vector<int>> children(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    g[static_cast<size_t>(j)] = Classify(s.joints[static_cast<size_t>(j)].name);
    if (j > 0) children[static_cast<size_t>(s.joints[static_cast<size_t>(j)].parent)].push_back(j);
  }
  auto first = [&](Part part, Side side) -> int {
    for (int j = 0; j < n; ++j) {
      if (g[static_cast<size_t>(j)].part == part && g[static_cast<size_t>(j)].side == side) return j;
    }
    return -1;
  };
  // The child that carries a chain on: the one with the deepest subtree (at a hand, a middle
  // finger among equals).
  std::vector<int> depth(static_cast<size_t>(n), 0);
  for (int j = n - 1; j > 0; --j) {
    int& d = depth[static_cast<size_t>(s.joints[static_cast<size_t>(j)].parent)];
    d = std::max(d, depth[static_cast<size_t>(j)] + 1);
  }
  auto next = [&](int j) -> int {
    if (j < 0) return -1;
    int best = -1;
    for (int c : children[static_cast<size_t>(j)]) {
      if (best < 0 || depth[static_cast<size_t>(c)] > depth[static_cast<size_t>(best)] ||
          (g[static_cast<size_t>(c)].middle && !g[static_cast<size_t>(best)].middle && depth[static_cast<size_t>(c)] == depth[static_cast<size_t>(best)])) {
        best = c;
      }
    }
    return best;
  };
  // The end of a chain below j: its leaf, as an End Site where it has one; a chain that ends
  // at j itself (CesiumMan's hands, a head without a top) ends there, a bone of no length that
  // retargeting turns without lining up its rest direction.
  auto tip = [&](int j) -> std::optional<rig::BonePoint> {
    if (j < 0) return std::nullopt;
    int leaf = j;
    for (int c = next(j); c >= 0; c = next(c)) leaf = c;
    return rig::BonePoint{s.joints[static_cast<size_t>(leaf)].name, s.joints[static_cast<size_t>(leaf)].end_site.has_value()};
  };
  auto is_ancestor = [&](int a, int j) {
    for (; j >= 0; j = s.joints[static_cast<size_t>(j)].parent) {
      if (j == a) return true;
    }
    return false;
  };
  std::array<std::optional<rig::BonePoint>, rig::kNumBoneRoles> found;
  auto set = [&](R role, int j) {
    if (j >= 0) found[static_cast<size_t>(role)] = rig::BonePoint{s.joints[static_cast<size_t>(j)].name, false};
  };
  int hips = std::max(0, first(Part::kHips, Side::kNone));
  set(R::kHips, hips);
  // Limbs: the part's own word, else the place along the chain from its top.
  struct Limb {
    Side side;
    R top, mid, end, tip;
    Part top_part, mid_part, end_part, generic;  // generic: a limb word alone ("arm_joint_L_4")
  };
  const Limb limbs[] = {
      {Side::kLeft, R::kLeftShoulder, R::kLeftElbow, R::kLeftWrist, R::kLeftHandTip, Part::kUpperArm, Part::kForearm, Part::kHand, Part::kArm},
      {Side::kRight, R::kRightShoulder, R::kRightElbow, R::kRightWrist, R::kRightHandTip, Part::kUpperArm, Part::kForearm, Part::kHand, Part::kArm},
      {Side::kLeft, R::kLeftHip, R::kLeftKnee, R::kLeftAnkle, R::kLeftToe, Part::kThigh, Part::kShin, Part::kFoot, Part::kLeg},
      {Side::kRight, R::kRightHip, R::kRightKnee, R::kRightAnkle, R::kRightToe, Part::kThigh, Part::kShin, Part::kFoot, Part::kLeg},
  };
  std::array<int, rig::kNumBoneRoles> joint_of{};
  joint_of.fill(-1);
  for (const Limb& l : limbs) {
    int top = first(l.top_part, l.side);
    if (top < 0) top = first(l.generic, l.side);
    if (top < 0) top = next(first(l.top_part == Part::kUpperArm ? Part::kClavicle : Part::kPelvisSide, l.side));
    int mid = first(l.mid_part, l.side);
    if (mid < 0 || !is_ancestor(top, mid)) mid = next(top);
    int end = first(l.end_part, l.side);
    // A foot outside the leg's chain (an IK target, as in RobotExpressive) is not its foot.
    if (end < 0 || !is_ancestor(mid, end)) end = next(mid) >= 0 ? next(mid) : mid;
    set(l.top, top);
    set(l.mid, mid);
    set(l.end, end);
    // A chain that ends at its middle joint with an End Site there (a shin whose IK foot
    // AttachIkFeet found): the end is that End Site, the shin's end, not the knee.
    if (end == mid && end >= 0 && s.joints[static_cast<size_t>(end)].end_site) {
      found[static_cast<size_t>(l.end)] = rig::BonePoint{s.joints[static_cast<size_t>(end)].name, true};
    }
    joint_of[static_cast<size_t>(l.top)] = top;
    if (l.tip == R::kLeftToe || l.tip == R::kRightToe) {
      const int toe = first(Part::kToe, l.side);
      if (toe >= 0 && is_ancestor(end, toe)) {
        found[static_cast<size_t>(l.tip)] = tip(toe).value_or(rig::BonePoint{s.joints[static_cast<size_t>(toe)].name, false});
        continue;
      }
    }
    found[static_cast<size_t>(l.tip)] = tip(end);
  }
  // The hips turn the legs and the trunk together: where the legs meet when the joint named
  // hips is not (RobotExpressive's legs hang from "Body", above its "Hips").
  const int lh = joint_of[static_cast<size_t>(R::kLeftHip)], rh = joint_of[static_cast<size_t>(R::kRightHip)];
  if (lh >= 0 && rh >= 0 && !(is_ancestor(hips, lh) && is_ancestor(hips, rh))) {
    for (int a = s.joints[static_cast<size_t>(lh)].parent; a >= 0; a = s.joints[static_cast<size_t>(a)].parent) {
      if (is_ancestor(a, rh)) {
        hips = a;
        break;
      }
    }
    set(R::kHips, hips);
  }
  // The chest: where the two arms meet; the spine the first joint above the hips toward it.
  const int ls = joint_of[static_cast<size_t>(R::kLeftShoulder)], rs = joint_of[static_cast<size_t>(R::kRightShoulder)];
  int chest = -1;
  if (ls >= 0 && rs >= 0) {
    for (int a = s.joints[static_cast<size_t>(ls)].parent; a >= 0 && chest < 0; a = s.joints[static_cast<size_t>(a)].parent) {
      if (is_ancestor(a, rs)) chest = a;
    }
  }
  // Clavicles and other side joints are not the chest: go up to the first central joint.
  while (chest > 0 && g[static_cast<size_t>(chest)].side != Side::kNone) chest = s.joints[static_cast<size_t>(chest)].parent;
  set(R::kChest, chest);
  int spine = chest;
  for (int j = chest; j >= 0 && j != hips; j = s.joints[static_cast<size_t>(j)].parent) {
    if (s.joints[static_cast<size_t>(j)].parent == hips) spine = j;
  }
  set(R::kSpine, spine);
  int head = first(Part::kHead, Side::kNone);
  int neck = first(Part::kNeck, Side::kNone);
  if (chest >= 0) {
    // Toward the head: the chest's child that is neither arm's.
    int up = -1;
    for (int c : children[static_cast<size_t>(chest)]) {
      if ((ls >= 0 && is_ancestor(c, ls)) || (rs >= 0 && is_ancestor(c, rs))) continue;
      if (up < 0 || depth[static_cast<size_t>(c)] > depth[static_cast<size_t>(up)]) up = c;
    }
    if (neck < 0) neck = up;
    if (head < 0) head = next(neck) >= 0 ? next(neck) : neck;
  }
  // Of a chain of neck joints (CMU's Neck, Neck1), the one the head hangs from.
  if (head > 0 && g[static_cast<size_t>(s.joints[static_cast<size_t>(head)].parent)].part == Part::kNeck) neck = s.joints[static_cast<size_t>(head)].parent;
  set(R::kNeck, neck);
  set(R::kHead, head);
  const int head_top = first(Part::kHeadTop, Side::kNone);
  if (head_top >= 0) set(R::kHeadTop, head_top);
  else found[static_cast<size_t>(R::kHeadTop)] = tip(head);

  rig::BoneMap map;
  map.name = "auto";
  std::string missing;
  for (int r = 0; r < rig::kNumBoneRoles; ++r) {
    if (found[static_cast<size_t>(r)]) map.roles[static_cast<size_t>(r)] = {*found[static_cast<size_t>(r)]};
    else missing += std::string(missing.empty() ? "" : ", ") + rig::BoneRoleName(static_cast<R>(r));
  }
  if (!missing.empty()) {
    return NotFoundError("automatic bone map: no joint found for " + missing + " (give a bone map file with --map; rigs/maps/ has examples)");
  }
  return map;
}

std::vector<Follower> AttachIkFeet(rig::Skeleton* skeleton, const rig::Pose& rest) {
  rig::Skeleton& s = *skeleton;
  const int n = s.num_joints();
  std::vector<Follower> out;
  std::vector<Guess> g(static_cast<size_t>(n));
  std::vector<int> children(static_cast<size_t>(n), 0);
  for (int j = 0; j < n; ++j) {
    g[static_cast<size_t>(j)] = Classify(s.joints[static_cast<size_t>(j)].name);
    if (j > 0) ++children[static_cast<size_t>(s.joints[static_cast<size_t>(j)].parent)];
  }
  auto is_ancestor = [&](int a, int j) {
    for (; j >= 0; j = s.joints[static_cast<size_t>(j)].parent) {
      if (j == a) return true;
    }
    return false;
  };
  rig::Pose pose = rest.local_rotations.empty() ? rig::RestPose(s) : rest;
  pose.local_translations.clear();
  std::vector<Eigen::Isometry3d> world(static_cast<size_t>(n));
  if (!rig::ComputeWorldTransforms(s, pose, world)) return out;
  for (const Side side : {Side::kLeft, Side::kRight}) {
    int shin = -1, foot = -1;
    for (int j = 0; j < n; ++j) {
      const Guess& x = g[static_cast<size_t>(j)];
      if (x.side != side) continue;
      if (x.part == Part::kShin && shin < 0) shin = j;
      if (x.part == Part::kFoot && foot < 0) foot = j;
    }
    if (shin < 0 || foot < 0 || children[static_cast<size_t>(shin)] > 0 || s.joints[static_cast<size_t>(shin)].end_site) continue;
    if (is_ancestor(shin, foot) || is_ancestor(foot, shin)) continue;
    s.joints[static_cast<size_t>(shin)].end_site = world[static_cast<size_t>(shin)].inverse() * world[static_cast<size_t>(foot)].translation();
    out.push_back({foot, shin});
  }
  std::sort(out.begin(), out.end(), [](const Follower& a, const Follower& b) { return a.joint < b.joint; });
  return out;
}

std::string FormatBoneMap(const rig::Skeleton& skeleton, const rig::ResolvedBoneMap& roles) {
  std::string out;
  for (int r = 0; r < rig::kNumBoneRoles; ++r) {
    const rig::ResolvedBonePoint& p = roles[static_cast<size_t>(r)];
    std::string name = rig::BoneRoleName(static_cast<rig::BoneRole>(r));
    name.resize(std::max<size_t>(name.size() + 1, 16), ' ');
    out += "  " + name + (p.joint >= 0 ? skeleton.joints[static_cast<size_t>(p.joint)].name + (p.end_site ? " (end site)" : "") : "-") + "\n";
  }
  return out;
}

}  // namespace geomocap::retarget
