#include "geomocap/rig/skeleton.h"

#include <cmath>
#include <numbers>
#include <unordered_map>

namespace geomocap::rig {
namespace {

std::string JointLabel(const Skeleton& skeleton, int index) {
  return "joint " + std::to_string(index) + " '" + skeleton.joints[static_cast<size_t>(index)].name + "'";
}

bool IsFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

const char* RotationOrderName(RotationOrder order) {
  switch (order) {
    case RotationOrder::kXYZ: return "XYZ";
    case RotationOrder::kXZY: return "XZY";
    case RotationOrder::kYXZ: return "YXZ";
    case RotationOrder::kYZX: return "YZX";
    case RotationOrder::kZXY: return "ZXY";
    case RotationOrder::kZYX: return "ZYX";
  }
  return "unknown";
}

bool ParseRotationOrder(std::string_view name, RotationOrder* order) {
  for (RotationOrder o : {RotationOrder::kXYZ, RotationOrder::kXZY, RotationOrder::kYXZ, RotationOrder::kYZX,
                          RotationOrder::kZXY, RotationOrder::kZYX}) {
    if (name == RotationOrderName(o)) {
      *order = o;
      return true;
    }
  }
  return false;
}

Eigen::Quaterniond EulerToQuaternion(const Eigen::Vector3d& angles_rad, RotationOrder order) {
  const Eigen::Quaterniond x(Eigen::AngleAxisd(angles_rad.x(), Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond y(Eigen::AngleAxisd(angles_rad.y(), Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond z(Eigen::AngleAxisd(angles_rad.z(), Eigen::Vector3d::UnitZ()));
  switch (order) {
    case RotationOrder::kXYZ: return x * y * z;
    case RotationOrder::kXZY: return x * z * y;
    case RotationOrder::kYXZ: return y * x * z;
    case RotationOrder::kYZX: return y * z * x;
    case RotationOrder::kZXY: return z * x * y;
    case RotationOrder::kZYX: return z * y * x;
  }
  return Eigen::Quaterniond::Identity();
}

int Skeleton::FindJoint(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Status Skeleton::Validate() const {
  if (joints.empty()) return InvalidArgumentError("skeleton has no joints");
  std::unordered_map<std::string_view, int> seen;
  seen.reserve(joints.size());
  for (int i = 0; i < num_joints(); ++i) {
    const Joint& joint = joints[static_cast<size_t>(i)];
    if (joint.name.empty()) return InvalidArgumentError("joint " + std::to_string(i) + " has an empty name");
    const auto [it, inserted] = seen.emplace(joint.name, i);
    if (!inserted) {
      return InvalidArgumentError(JointLabel(*this, i) + ": duplicate name, already used by joint " +
                                  std::to_string(it->second));
    }
    if (i == 0 && joint.parent != -1) {
      return InvalidArgumentError(JointLabel(*this, i) +
                                  ": the root must come first and have parent -1, found parent " +
                                  std::to_string(joint.parent));
    }
    if (i > 0 && joint.parent == -1) {
      return InvalidArgumentError(JointLabel(*this, i) + ": a second root (parent -1); only joint 0 may be a root");
    }
    if (i > 0 && (joint.parent < 0 || joint.parent >= i)) {
      return InvalidArgumentError(JointLabel(*this, i) + ": parent " + std::to_string(joint.parent) +
                                  " is not an earlier joint (joints must be in topological order)");
    }
    if (!IsFinite(joint.rest_offset)) return InvalidArgumentError(JointLabel(*this, i) + ": rest offset is not finite");
    if (joint.end_site && !IsFinite(*joint.end_site)) {
      return InvalidArgumentError(JointLabel(*this, i) + ": End Site offset is not finite");
    }
  }
  return Status::Ok();
}

Eigen::Vector3d QuaternionToEuler(const Eigen::Quaterniond& q, RotationOrder order, const Eigen::Vector3d& near) {
  const std::array<int, 3> ax = RotationAxes(order);
  const Eigen::Vector3d e = q.normalized().toRotationMatrix().eulerAngles(ax[0], ax[1], ax[2]);
  // Listed-order angles (e) -> by axis; both solutions of a Tait-Bryan triple.
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_distance = 1e300;
  const Eigen::Vector3d candidates[2] = {e, Eigen::Vector3d(e[0] + std::numbers::pi, std::numbers::pi - e[1], e[2] + std::numbers::pi)};
  for (const Eigen::Vector3d& c : candidates) {
    Eigen::Vector3d by_axis;
    for (size_t k = 0; k < 3; ++k) by_axis[ax[k]] = c[static_cast<int>(k)];
    if (!EulerToQuaternion(by_axis, order).isApprox(q.normalized(), 1e-9) &&
        !EulerToQuaternion(by_axis, order).coeffs().isApprox(-q.normalized().coeffs(), 1e-9)) {
      continue;  // not this order's identity for these axes
    }
    double d = 0;
    for (int k = 0; k < 3; ++k) {
      by_axis[k] += 2 * std::numbers::pi * std::round((near[k] - by_axis[k]) / (2 * std::numbers::pi));  // unwrap toward `near`
      d += (by_axis[k] - near[k]) * (by_axis[k] - near[k]);
    }
    if (d < best_distance) best_distance = d, best = by_axis;
  }
  // Gimbal lock: only a0 + a2 or a0 - a2 is fixed; move along that line to the point nearest
  // `near` (and keep it only if it is still the same rotation).
  if (std::abs(std::cos(best[ax[1]])) < 1e-3) {
    const Eigen::Quaterniond target = q.normalized();
    for (double sign : {1.0, -1.0}) {
      const double t = ((near[ax[0]] - best[ax[0]]) + sign * (near[ax[2]] - best[ax[2]])) / 2;
      Eigen::Vector3d c = best;
      c[ax[0]] += t, c[ax[2]] += sign * t;
      if (EulerToQuaternion(c, order).angularDistance(target) < 1e-6) return c;
    }
  }
  return best;
}

}  // namespace geomocap::rig
