#include "geomocap/evaluation/retarget_eval.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "geomocap/rig/kinematics.h"
#include "geomocap/core/percentile.h"

namespace geomocap::pipeline {
namespace {

using R = rig::BoneRole;
// Slides are given in cm for a subject of this height, whatever the files' units.
constexpr double kHeightM = 1.75;
constexpr std::array<R, 5> kEffectors = {R::kHeadTop, R::kLeftHandTip, R::kRightHandTip, R::kLeftToe, R::kRightToe};
// The bones whose directions are compared: carrier -> next role (retarget.h's).
constexpr std::array<std::pair<R, R>, 16> kBones = {{
    {R::kSpine, R::kChest}, {R::kChest, R::kNeck}, {R::kNeck, R::kHead}, {R::kHead, R::kHeadTop},
    {R::kLeftShoulder, R::kLeftElbow}, {R::kLeftElbow, R::kLeftWrist}, {R::kLeftWrist, R::kLeftHandTip},
    {R::kRightShoulder, R::kRightElbow}, {R::kRightElbow, R::kRightWrist}, {R::kRightWrist, R::kRightHandTip},
    {R::kLeftHip, R::kLeftKnee}, {R::kLeftKnee, R::kLeftAnkle}, {R::kLeftAnkle, R::kLeftToe},
    {R::kRightHip, R::kRightKnee}, {R::kRightKnee, R::kRightAnkle}, {R::kRightAnkle, R::kRightToe},
}};

// The skeleton's canonical frame and scale, from its rest pose (as retarget.h defines them).
struct Frame {
  Eigen::Matrix3d to_canonical;
  double height = 1;  // head top above the lowest foot point at rest
};

Frame MakeFrame(const retarget::Character& c) { return {retarget::CanonicalAxes(c), retarget::StandingHeight(c)}; }

}  // namespace

StatusOr<RetargetEval> EvaluateRetarget(const rig::Clip& clip, const retarget::Character& source, const rig::Clip& retargeted,
                                        const retarget::Character& target) {
  if (clip.num_frames() != retargeted.num_frames()) {
    return InvalidArgumentError("retarget evaluation: " + std::to_string(clip.num_frames()) + " source frames, " +
                                std::to_string(retargeted.num_frames()) + " retargeted");
  }
  const Frame fs = MakeFrame(source), ft = MakeFrame(target);
  const int n = clip.num_frames();
  RetargetEval out;
  out.frames = n;
  std::vector<Eigen::Isometry3d> ws(source.skeleton.joints.size()), wt(target.skeleton.joints.size()), previous;
  std::vector<double> effector;
  // The bones both skeletons give a length at rest (a bone of no length has no direction).
  std::vector<Eigen::Isometry3d> rest_s(source.skeleton.joints.size()), rest_t(target.skeleton.joints.size());
  rig::ComputeWorldTransforms(source.skeleton, source.rest, rest_s);
  rig::ComputeWorldTransforms(target.skeleton, target.rest, rest_t);
  std::vector<std::pair<R, R>> bones;
  for (const auto& [a, b] : kBones) {
    const double ls = (retarget::RolePosition(source, rest_s, b) - retarget::RolePosition(source, rest_s, a)).norm() / fs.height;
    const double lt = (retarget::RolePosition(target, rest_t, b) - retarget::RolePosition(target, rest_t, a)).norm() / ft.height;
    if (ls > 1e-3 && lt > 1e-3) bones.emplace_back(a, b);
  }
  std::vector<double> direction;
  std::vector<std::vector<double>> per_bone(bones.size());
  // Per foot, per frame: canonical position in heights (source) and in metres-equivalent (target).
  std::array<std::vector<Eigen::Vector3d>, 2> foot_s, foot_t;
  std::array<std::vector<double>, 2> feet_t;  // per foot, per frame: the lower of toe and ankle, along up
  long flipped = 0;
  for (int f = 0; f < n; ++f) {
    rig::ComputeWorldTransforms(source.skeleton, clip.poses[static_cast<size_t>(f)], ws);
    rig::ComputeWorldTransforms(target.skeleton, retargeted.poses[static_cast<size_t>(f)], wt);
    for (R r : kEffectors) {
      const Eigen::Vector3d a = fs.to_canonical * (retarget::RolePosition(source, ws, r) - retarget::RolePosition(source, ws, R::kHips)) / fs.height;
      const Eigen::Vector3d b = ft.to_canonical * (retarget::RolePosition(target, wt, r) - retarget::RolePosition(target, wt, R::kHips)) / ft.height;
      effector.push_back(100 * (a - b).norm());
    }
    for (size_t k = 0; k < bones.size(); ++k) {
      const auto& [a, b] = bones[k];
      const Eigen::Vector3d ds = fs.to_canonical * (retarget::RolePosition(source, ws, b) - retarget::RolePosition(source, ws, a));
      const Eigen::Vector3d dt = ft.to_canonical * (retarget::RolePosition(target, wt, b) - retarget::RolePosition(target, wt, a));
      if (ds.norm() < 1e-12 || dt.norm() < 1e-12) continue;
      const double angle = std::acos(std::clamp(ds.normalized().dot(dt.normalized()), -1.0, 1.0)) * 180 / std::numbers::pi;
      direction.push_back(angle);
      per_bone[k].push_back(angle);
    }
    for (int side = 0; side < 2; ++side) {
      const R ankle = side == 0 ? R::kLeftAnkle : R::kRightAnkle;
      feet_t[static_cast<size_t>(side)].push_back(std::min((ft.to_canonical * retarget::RolePosition(target, wt, ankle)).y(),
                                                           (ft.to_canonical * retarget::RolePosition(target, wt, side == 0 ? R::kLeftToe : R::kRightToe)).y()));
    }
    for (int side = 0; side < 2; ++side) {
      const R toe = side == 0 ? R::kLeftToe : R::kRightToe;
      foot_s[static_cast<size_t>(side)].push_back(fs.to_canonical * retarget::RolePosition(source, ws, toe) / fs.height);
      foot_t[static_cast<size_t>(side)].push_back(ft.to_canonical * retarget::RolePosition(target, wt, toe));
    }
    if (f > 0) {
      bool flip = false;
      for (size_t j = 0; j < wt.size() && !flip; ++j) {
        const Eigen::Quaterniond a(previous[j].rotation()), b(wt[j].rotation());
        flip = a.angularDistance(b) > std::numbers::pi / 2;
      }
      flipped += flip ? 1 : 0;
    }
    previous = wt;
  }
  out.effector_median_pct = Percentile(effector, 0.5);
  out.effector_p90_pct = Percentile(effector, 0.9);
  out.effector_max_pct = effector.empty() ? 0 : *std::max_element(effector.begin(), effector.end());
  out.flipped_frames_share = n > 1 ? static_cast<double>(flipped) / (n - 1) : 0;
  out.direction_median_deg = Percentile(direction, 0.5);
  out.direction_p90_deg = Percentile(direction, 0.9);
  out.direction_max_deg = direction.empty() ? 0 : *std::max_element(direction.begin(), direction.end());
  for (size_t k = 0; k < bones.size(); ++k) {
    const double m = Percentile(per_bone[k], 0.5);
    if (m >= out.worst_bone_median_deg) {
      out.worst_bone_median_deg = m;
      out.worst_bone = rig::BoneRoleName(bones[k].first);
    }
  }

  // Contacts as foot locking finds them in the source.
  std::vector<double> slide_s, slide_t;
  auto horizontal = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::hypot(a.x() - b.x(), a.z() - b.z()); };
  for (const retarget::Contact& c : retarget::DetectFootContacts(clip, source)) {
    const auto& s = foot_s[static_cast<size_t>(c.side)];
    const auto& t = foot_t[static_cast<size_t>(c.side)];
    slide_s.push_back(100 * kHeightM * horizontal(s[static_cast<size_t>(c.end - 1)], s[static_cast<size_t>(c.begin)]));
    slide_t.push_back(100 * kHeightM / ft.height * horizontal(t[static_cast<size_t>(c.end - 1)], t[static_cast<size_t>(c.begin)]));
  }
  std::vector<double> heights;
  for (const retarget::Contact& c : retarget::DetectFootContacts(clip, source)) {
    for (int f = c.begin; f < c.end; ++f) heights.push_back(100 * kHeightM / ft.height * std::abs(feet_t[static_cast<size_t>(c.side)][static_cast<size_t>(f)]));
  }
  out.foot_height_median_cm = Percentile(heights, 0.5);
  out.foot_height_max_cm = heights.empty() ? 0 : *std::max_element(heights.begin(), heights.end());
  out.contacts = static_cast<int>(slide_t.size());
  out.source_slide_median_cm = Percentile(slide_s, 0.5);
  out.target_slide_median_cm = Percentile(slide_t, 0.5);
  out.target_slide_max_cm = slide_t.empty() ? 0 : *std::max_element(slide_t.begin(), slide_t.end());
  return out;
}

}  // namespace geomocap::pipeline
