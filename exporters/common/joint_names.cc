#include "geomocap/exporters/joint_names.h"

#include <cctype>
#include <set>

namespace geomocap::exporters {
namespace {

using R = rig::BoneRole;

}  // namespace

const char* RetargetBoneName(R role, bool leaf) {
  switch (role) {
    case R::kHips: return "Hips";
    case R::kSpine: return "Spine";
    case R::kChest: return "Spine1";
    case R::kNeck: return "Neck";
    case R::kHead: return "Head";
    case R::kHeadTop: return "HeadTop_End";
    case R::kLeftShoulder: return "LeftArm";
    case R::kLeftElbow: return "LeftForeArm";
    case R::kLeftWrist: return "LeftHand";
    case R::kLeftHandTip: return "LeftHandTip_End";
    case R::kRightShoulder: return "RightArm";
    case R::kRightElbow: return "RightForeArm";
    case R::kRightWrist: return "RightHand";
    case R::kRightHandTip: return "RightHandTip_End";
    case R::kLeftHip: return "LeftUpLeg";
    case R::kLeftKnee: return "LeftLeg";
    case R::kLeftAnkle: return "LeftFoot";
    case R::kLeftToe: return leaf ? "LeftToe_End" : "LeftToeBase";
    case R::kRightHip: return "RightUpLeg";
    case R::kRightKnee: return "RightLeg";
    case R::kRightAnkle: return "RightFoot";
    case R::kRightToe: return leaf ? "RightToe_End" : "RightToeBase";
  }
  return "Joint";
}

namespace {

std::string Sanitise(const std::string& name, bool avoid_root) {
  std::string out = name.empty() ? "Joint" : name;
  for (char& c : out) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) c = '_';
  }
  std::string lower = out;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (avoid_root && lower == "root") out += "_joint";
  return out;
}

}  // namespace

std::vector<std::string> ExportJointNames(const rig::Skeleton& skeleton, BoneNames names, const rig::BoneMap* map, bool avoid_root) {
  const size_t n = skeleton.joints.size();
  std::vector<const char*> by_role(n, nullptr);
  std::vector<bool> leaf(n, true);
  for (size_t j = 1; j < n; ++j) leaf[static_cast<size_t>(skeleton.joints[j].parent)] = false;
  if (names == BoneNames::kRetarget && map != nullptr) {
    if (auto resolved = rig::ResolveBoneMap(*map, skeleton); resolved.ok()) {
      for (int r = 0; r < rig::kNumBoneRoles; ++r) {
        const rig::ResolvedBonePoint& p = (*resolved)[static_cast<size_t>(r)];
        if (p.joint >= 0 && !p.end_site && by_role[static_cast<size_t>(p.joint)] == nullptr) {
          by_role[static_cast<size_t>(p.joint)] = RetargetBoneName(static_cast<R>(r), leaf[static_cast<size_t>(p.joint)]);
        }
      }
    }
  }
  std::vector<std::string> out(n);
  std::set<std::string> used;
  for (size_t j = 0; j < n; ++j) {
    std::string name = by_role[j] ? by_role[j] : Sanitise(skeleton.joints[j].name, avoid_root);
    const std::string base = name;
    for (int k = 2; used.count(name); ++k) name = base + "_" + std::to_string(k);
    used.insert(name);
    out[j] = name;
  }
  return out;
}

}  // namespace geomocap::exporters
