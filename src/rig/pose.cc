#include "geomocap/rig/pose.h"

#include <cmath>

namespace geomocap::rig {
namespace {

// Unit-norm tolerance: BVH degrees printed with 6 decimals give quaternions within ~1e-12 of
// unit length; 1e-6 still flags a caller who forgot to normalise.
constexpr double kUnitNormTolerance = 1e-6;

std::string JointLabel(const Skeleton& skeleton, size_t index) {
  return "joint " + std::to_string(index) + " '" + skeleton.joints[index].name + "'";
}

}  // namespace

Pose RestPose(const Skeleton& skeleton) {
  Pose pose;
  if (!skeleton.joints.empty()) pose.root_translation = skeleton.joints[0].rest_offset;
  pose.local_rotations.assign(skeleton.joints.size(), Eigen::Quaterniond::Identity());
  return pose;
}

Status ValidatePose(const Skeleton& skeleton, const Pose& pose) {
  const size_t n = skeleton.joints.size();
  if (pose.local_rotations.size() != n) {
    return InvalidArgumentError("pose has " + std::to_string(pose.local_rotations.size()) +
                                " rotations, the skeleton " + std::to_string(n) + " joints");
  }
  if (!pose.local_translations.empty() && pose.local_translations.size() != n) {
    return InvalidArgumentError("pose has " + std::to_string(pose.local_translations.size()) +
                                " local translations, expected 0 or " + std::to_string(n));
  }
  if (!pose.root_translation.allFinite()) {
    return InvalidArgumentError((n > 0 ? JointLabel(skeleton, 0) : std::string("root")) +
                                ": root translation is not finite");
  }
  for (size_t j = 0; j < n; ++j) {
    const Eigen::Quaterniond& q = pose.local_rotations[j];
    if (!q.coeffs().allFinite()) return InvalidArgumentError(JointLabel(skeleton, j) + ": rotation is not finite");
    if (std::abs(q.norm() - 1.0) > kUnitNormTolerance) {
      return InvalidArgumentError(JointLabel(skeleton, j) + ": rotation is not a unit quaternion (norm " +
                                  std::to_string(q.norm()) + ")");
    }
    if (!pose.local_translations.empty() && !pose.local_translations[j].allFinite()) {
      return InvalidArgumentError(JointLabel(skeleton, j) + ": local translation is not finite");
    }
  }
  return Status::Ok();
}

Status Clip::Validate() const {
  GEOMOCAP_RETURN_IF_ERROR(skeleton.Validate());
  if (!std::isfinite(frame_time_s) || frame_time_s <= 0) {
    return InvalidArgumentError("frame time " + std::to_string(frame_time_s) + " s is not finite and positive");
  }
  for (size_t k = 0; k < poses.size(); ++k) {
    GEOMOCAP_RETURN_IF_ERROR(ValidatePose(skeleton, poses[k]).WithContext("frame " + std::to_string(k) + ": "));
  }
  if (!confidence.empty()) {
    const size_t n = skeleton.joints.size();
    if (confidence.size() != poses.size() * n) {
      return InvalidArgumentError("confidence has " + std::to_string(confidence.size()) + " values, not " +
                                  std::to_string(poses.size()) + " frames x " + std::to_string(n) + " joints");
    }
    for (size_t i = 0; i < confidence.size(); ++i) {
      if (!(confidence[i] >= 0 && confidence[i] <= 1)) {
        return InvalidArgumentError("frame " + std::to_string(i / n) + ": joint " + std::to_string(i % n) + " '" +
                                    skeleton.joints[i % n].name + "': confidence " + std::to_string(confidence[i]) +
                                    " is outside [0, 1]");
      }
    }
  }
  return Status::Ok();
}

}  // namespace geomocap::rig
