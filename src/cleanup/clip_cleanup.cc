#include "geomocap/cleanup/clip_cleanup.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "geomocap/core/percentile.h"
#include "geomocap/ik/solver.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::cleanup {

using R = rig::BoneRole;

namespace {

// The lowest foot point per frame along the canonical up.
std::vector<double> LowestFootPoints(const rig::Clip& clip, const retarget::Character& c) {
  const Eigen::Matrix3d k = retarget::CanonicalAxes(c);
  std::vector<Eigen::Isometry3d> w(c.skeleton.joints.size());
  std::vector<double> low;
  low.reserve(clip.poses.size());
  for (const rig::Pose& pose : clip.poses) {
    rig::ComputeWorldTransforms(c.skeleton, pose, w);
    double y = std::numeric_limits<double>::infinity();
    for (R role : {R::kLeftToe, R::kRightToe, R::kLeftAnkle, R::kRightAnkle}) y = std::min(y, (k * retarget::RolePosition(c, w, role)).y());
    low.push_back(y);
  }
  return low;
}

// `q` moved to the nearest Euler angles (in `order`, unwrapped near `near`'s) within
// `limits`; true when it had to move.
bool ClampToLimits(rig::RotationOrder order, const rig::JointLimits& limits, const Eigen::Quaterniond& near, Eigen::Quaterniond* q) {
  if (ik::WithinLimits(*q, order, limits, 0.5)) return false;
  const Eigen::Vector3d start = rig::QuaternionToEuler(near, order);
  Eigen::Vector3d e = rig::QuaternionToEuler(*q, order, start);
  constexpr double kDeg = std::numbers::pi / 180;
  for (int a = 0; a < 3; ++a) e[a] = std::clamp(e[a], limits.min_deg[a] * kDeg, limits.max_deg[a] * kDeg);
  *q = rig::EulerToQuaternion(e, order);
  return true;
}

}  // namespace

double MeanContactSlide(const rig::Clip& clip, const retarget::Character& c, const std::vector<retarget::Contact>& contacts) {
  if (contacts.empty()) return 0;
  const Eigen::Matrix3d k = retarget::CanonicalAxes(c);
  std::vector<Eigen::Isometry3d> w(c.skeleton.joints.size());
  auto toe = [&](int frame, int side) {
    rig::ComputeWorldTransforms(c.skeleton, clip.poses[static_cast<size_t>(frame)], w);
    return Eigen::Vector3d(k * retarget::RolePosition(c, w, side == 0 ? R::kLeftToe : R::kRightToe));
  };
  double sum = 0;
  for (const retarget::Contact& contact : contacts) {
    const Eigen::Vector3d a = toe(contact.begin, contact.side), b = toe(contact.end - 1, contact.side);
    sum += std::hypot(a.x() - b.x(), a.z() - b.z());
  }
  return sum / static_cast<double>(contacts.size());
}

Status CleanUpClip(const retarget::Character& character, const std::vector<rig::JointLimits>& limits, const CleanupOptions& options,
                   rig::Clip* clip, CleanupReport* report) {
  GEOMOCAP_RETURN_IF_ERROR(clip->Validate());
  *report = CleanupReport{};
  if (clip->poses.empty()) return Status::Ok();
  if (!limits.empty() && limits.size() != clip->skeleton.joints.size()) {
    return InvalidArgumentError("clean-up: " + std::to_string(limits.size()) + " joint limits for " +
                                std::to_string(clip->skeleton.joints.size()) + " joints");
  }
  report->jitter_before_deg = rig::RotationJitterDeg(*clip);
  switch (options.smoother) {
    case Smoother::kNone: break;
    case Smoother::kButterworth: GEOMOCAP_RETURN_IF_ERROR(rig::SmoothClipButterworth(options.butterworth, clip)); break;
    case Smoother::kOneEuro: GEOMOCAP_RETURN_IF_ERROR(rig::SmoothClipOneEuro(options.one_euro, clip)); break;
  }
  if (options.ground) {
    const double ground = Percentile(LowestFootPoints(*clip, character), options.ground_percentile);
    const Eigen::Vector3d up = retarget::CanonicalAxes(character).row(1).transpose();
    for (rig::Pose& p : clip->poses) {
      p.root_translation -= ground * up;
      if (!p.local_translations.empty()) p.local_translations[0] = p.root_translation;
    }
    report->ground_shift_m = -ground;
  }
  const std::vector<retarget::Contact> contacts = retarget::DetectFootContacts(*clip, character, options.contacts);
  report->contacts = static_cast<int>(contacts.size());
  report->slide_before_m = report->slide_after_m = MeanContactSlide(*clip, character, contacts);
  const bool lock = options.foot_lock == FootLockMode::kAlways ||
                    (options.foot_lock == FootLockMode::kAuto && report->slide_before_m > options.auto_slide_m);
  if (lock && !contacts.empty()) {
    const rig::Clip unlocked = *clip;
    retarget::LockContacts(contacts, character, options.contacts, clip);
    // The lock bends hip, knee and ankle by two-bone IK and keeps the foot's world
    // orientation, which knows no joint limits: every joint it moved past them is brought back
    // to the nearest angles within them (the toe then lands a little off its pin).
    if (!limits.empty()) {
      for (size_t f = 0; f < clip->poses.size(); ++f) {
        bool clamped = false;
        for (size_t j = 0; j < limits.size(); ++j) {
          Eigen::Quaterniond& q = clip->poses[f].local_rotations[j];
          if (q.isApprox(unlocked.poses[f].local_rotations[j], 1e-12)) continue;
          clamped |= ClampToLimits(clip->skeleton.joints[j].rotation_order, limits[j], unlocked.poses[f].local_rotations[j], &q);
        }
        report->lock_frames_clamped += clamped ? 1 : 0;
      }
    }
    report->foot_locked = true;
    report->slide_after_m = MeanContactSlide(*clip, character, contacts);
  }
  report->jitter_after_deg = rig::RotationJitterDeg(*clip);
  return Status::Ok();
}

bool ParseSmoothLevel(std::string_view name, SmoothLevel* level) {
  constexpr std::pair<std::string_view, SmoothLevel> kNames[] = {
      {"off", SmoothLevel::kOff}, {"low", SmoothLevel::kLow}, {"medium", SmoothLevel::kMedium}, {"high", SmoothLevel::kHigh}};
  for (const auto& [n, l] : kNames) {
    if (name != n) continue;
    *level = l;
    return true;
  }
  return false;
}

void SetSmoothing(SmoothLevel level, Smoother smoother, double fps, CleanupOptions* o) {
  if (level == SmoothLevel::kOff) {
    o->smoother = Smoother::kNone;
    return;
  }
  // Butterworth cut-off and One Euro minimum cut-off per level, Hz.
  const double butterworth_hz = level == SmoothLevel::kLow ? 10.0 : level == SmoothLevel::kMedium ? 6.0 : 3.0;
  const double one_euro_min_hz = level == SmoothLevel::kLow ? 3.0 : level == SmoothLevel::kMedium ? 1.5 : 0.7;
  o->smoother = smoother;
  o->butterworth.cutoff_hz = std::min(butterworth_hz, 0.4 * fps);
  o->one_euro.min_cutoff_hz = std::min(one_euro_min_hz, 0.4 * fps);
  o->one_euro.d_cutoff_hz = std::min(o->one_euro.d_cutoff_hz, 0.4 * fps);
}

}  // namespace geomocap::cleanup
