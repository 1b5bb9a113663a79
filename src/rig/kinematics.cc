#include "geomocap/rig/kinematics.h"

#include <algorithm>
#include <cmath>

namespace geomocap::rig {
namespace {

bool SizedFor(const Skeleton& skeleton, const Pose& pose) {
  const size_t n = skeleton.joints.size();
  return pose.local_rotations.size() == n && (pose.local_translations.empty() || pose.local_translations.size() == n);
}

const Eigen::Vector3d& LocalTranslation(const Skeleton& skeleton, const Pose& pose, size_t j) {
  if (j == 0) return pose.root_translation;
  return pose.local_translations.empty() ? skeleton.joints[j].rest_offset : pose.local_translations[j];
}

}  // namespace

bool ComputeWorldTransforms(const Skeleton& skeleton, const Pose& pose, std::span<Eigen::Isometry3d> world) {
  const size_t n = skeleton.joints.size();
  if (!SizedFor(skeleton, pose) || world.size() != n) return false;
  for (size_t j = 0; j < n; ++j) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = pose.local_rotations[j].toRotationMatrix();
    local.translation() = LocalTranslation(skeleton, pose, j);
    const int parent = skeleton.joints[j].parent;
    world[j] = parent < 0 ? local : world[static_cast<size_t>(parent)] * local;
  }
  return true;
}

bool SampleClip(const Clip& clip, double time_s, Pose* out) {
  if (out == nullptr || clip.poses.empty() || std::isnan(time_s)) return false;
  const size_t last = clip.poses.size() - 1;
  // Frame position u in [0, last]; values within 1e-9 of a frame snap to it so that sampling
  // at k * frame_time returns frame k exactly despite the rounding of the division.
  double u = clip.frame_time_s > 0 ? time_s / clip.frame_time_s : 0.0;
  u = std::clamp(u, 0.0, static_cast<double>(last));
  if (std::abs(u - std::round(u)) < 1e-9) u = std::round(u);
  const size_t i0 = static_cast<size_t>(std::floor(u));
  const size_t i1 = std::min(i0 + 1, last);
  const double alpha = u - static_cast<double>(i0);
  const Pose& a = clip.poses[i0];
  const Pose& b = clip.poses[i1];
  if (!SizedFor(clip.skeleton, a) || !SizedFor(clip.skeleton, b)) return false;

  const size_t n = clip.skeleton.joints.size();
  out->root_translation = (1.0 - alpha) * a.root_translation + alpha * b.root_translation;
  out->local_rotations.resize(n);
  for (size_t j = 0; j < n; ++j) {
    // Eigen's slerp flips the sign of the second quaternion when their dot product is negative:
    // the shortest arc, independent of the sign each frame happens to carry.
    out->local_rotations[j] = a.local_rotations[j].slerp(alpha, b.local_rotations[j]).normalized();
  }
  if (a.local_translations.empty() && b.local_translations.empty()) {
    out->local_translations.clear();
  } else {
    out->local_translations.resize(n);
    out->local_translations[0] = out->root_translation;
    for (size_t j = 1; j < n; ++j) {
      const Eigen::Vector3d& ta = LocalTranslation(clip.skeleton, a, j);
      const Eigen::Vector3d& tb = LocalTranslation(clip.skeleton, b, j);
      out->local_translations[j] = (1.0 - alpha) * ta + alpha * tb;
    }
  }
  return true;
}

}  // namespace geomocap::rig
