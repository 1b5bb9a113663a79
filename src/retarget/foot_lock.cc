#include <algorithm>
#include <cmath>

#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::retarget {

using R = rig::BoneRole;

std::vector<Contact> DetectFootContacts(const rig::Clip& clip, const Character& c, const FootLockOptions& o) {
  const Eigen::Matrix3d k = CanonicalAxes(c);
  const double height = StandingHeight(c);
  const int n = clip.num_frames();
  std::vector<Eigen::Isometry3d> w(c.skeleton.joints.size());
  std::vector<std::array<Eigen::Vector3d, 2>> toe(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    rig::ComputeWorldTransforms(c.skeleton, clip.poses[static_cast<size_t>(f)], w);
    toe[static_cast<size_t>(f)] = {k * RolePosition(c, w, R::kLeftToe), k * RolePosition(c, w, R::kRightToe)};
  }
  std::vector<Contact> out;
  for (int side = 0; side < 2; ++side) {
    int begin = -1;
    for (int f = 0; f <= n; ++f) {
      bool contact = false;
      if (f < n) {
        const Eigen::Vector3d& p = toe[static_cast<size_t>(f)][static_cast<size_t>(side)];
        const double speed = f > 0 ? (p - toe[static_cast<size_t>(f - 1)][static_cast<size_t>(side)]).norm() * clip.frame_rate_hz() : 0;
        contact = p.y() < o.height_fraction * height && speed < o.speed_fraction * height;
      }
      if (contact && begin < 0) begin = f;
      if (!contact && begin >= 0) {
        if (f - begin >= o.min_frames) out.push_back({side, begin, f});
        begin = -1;
      }
    }
  }
  return out;
}

void LockFeet(const std::vector<Contact>& contacts, const Character& target, const FootLockOptions& o, rig::Clip* clip) {
  const rig::Skeleton& s = target.skeleton;
  const int n = clip->num_frames();
  std::vector<Eigen::Isometry3d> w(s.joints.size());
  for (const Contact& c : contacts) {
    const int hip = target.roles[static_cast<size_t>(c.side == 0 ? R::kLeftHip : R::kRightHip)].joint;
    const int knee = target.roles[static_cast<size_t>(c.side == 0 ? R::kLeftKnee : R::kRightKnee)].joint;
    const int ankle = target.roles[static_cast<size_t>(c.side == 0 ? R::kLeftAnkle : R::kRightAnkle)].joint;
    // A leg the IK can work on: three distinct joints, each below the last.
    auto below = [&](int a, int j) {
      for (j = s.joints[static_cast<size_t>(j)].parent; j >= 0; j = s.joints[static_cast<size_t>(j)].parent) {
        if (j == a) return true;
      }
      return false;
    };
    if (hip <= 0 || !below(hip, knee) || !below(knee, ankle) || c.begin >= n) continue;
    // The toe is what rests on the ground (the contact is found on it; the heel may lift while
    // it stays): the pin is the toe's place as the contact begins, reached by moving the ankle
    // with the foot's orientation unchanged.
    const R toe = c.side == 0 ? R::kLeftToe : R::kRightToe;
    rig::ComputeWorldTransforms(s, clip->poses[static_cast<size_t>(c.begin)], w);
    const Eigen::Vector3d pin = RolePosition(target, w, toe);
    for (int f = std::max(0, c.begin - o.blend_frames); f < std::min(n, c.end + o.blend_frames); ++f) {
      const double weight = f < c.begin ? static_cast<double>(f - (c.begin - o.blend_frames) + 1) / (o.blend_frames + 1)
                            : f >= c.end ? static_cast<double>(c.end + o.blend_frames - f) / (o.blend_frames + 1)
                                         : 1.0;
      rig::Pose& pose = clip->poses[static_cast<size_t>(f)];
      rig::ComputeWorldTransforms(s, pose, w);
      const Eigen::Vector3d h = w[static_cast<size_t>(hip)].translation();
      const Eigen::Vector3d k = w[static_cast<size_t>(knee)].translation();
      const Eigen::Vector3d a = w[static_cast<size_t>(ankle)].translation();
      const Eigen::Vector3d goal = a + weight * (pin - RolePosition(target, w, toe));
      const double upper = (k - h).norm(), lower = (a - k).norm();
      if (upper < 1e-9 || lower < 1e-9) continue;
      // Within reach, short of straight: a straight leg has no bend plane to keep.
      const double d = std::clamp((goal - h).norm(), std::abs(upper - lower) + 1e-6, upper + lower - 1e-6);
      const Eigen::Vector3d u = (goal - h).normalized();
      Eigen::Vector3d bend = (k - h) - (k - h).dot(u) * u;
      if (bend.norm() < 1e-9) continue;
      bend.normalize();
      const double alpha = std::acos(std::clamp((upper * upper + d * d - lower * lower) / (2 * upper * d), -1.0, 1.0));
      const Eigen::Vector3d knee_new = h + upper * (std::cos(alpha) * u + std::sin(alpha) * bend);
      const Eigen::Quaterniond r1 = Eigen::Quaterniond::FromTwoVectors(k - h, knee_new - h);
      const Eigen::Vector3d ankle_after = h + r1 * (a - h);
      const Eigen::Quaterniond r2 = Eigen::Quaterniond::FromTwoVectors(ankle_after - knee_new, (h + d * u) - knee_new);
      // World turns into local rotations: the hip turns by r1; the knee, below it, by r2 on
      // top; the ankle keeps its world orientation, so the foot stays flat.
      auto world_rotation = [&](int j) { return Eigen::Quaterniond(w[static_cast<size_t>(j)].rotation()); };
      const int hp = s.joints[static_cast<size_t>(hip)].parent, kp = s.joints[static_cast<size_t>(knee)].parent,
                ap = s.joints[static_cast<size_t>(ankle)].parent;
      const Eigen::Quaterniond hip_world = r1 * world_rotation(hip);
      pose.local_rotations[static_cast<size_t>(hip)] = (world_rotation(hp).conjugate() * hip_world).normalized();
      const Eigen::Quaterniond knee_parent = kp == hip ? hip_world : r1 * world_rotation(kp);
      const Eigen::Quaterniond knee_world = r2 * r1 * world_rotation(knee);
      pose.local_rotations[static_cast<size_t>(knee)] = (knee_parent.conjugate() * knee_world).normalized();
      const Eigen::Quaterniond ankle_parent = ap == knee ? knee_world : r2 * r1 * world_rotation(ap);
      pose.local_rotations[static_cast<size_t>(ankle)] = (ankle_parent.conjugate() * world_rotation(ankle)).normalized();
    }
  }
}

}  // namespace geomocap::retarget
