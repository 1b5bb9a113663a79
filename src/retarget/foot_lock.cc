#include <algorithm>
#include <cmath>
#include <limits>

#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::retarget {

using R = rig::BoneRole;

namespace {

// Runs of frames where the tip (a toe, a hand tip) is below `max_height` (canonical, the
// ground at 0) and slower than `max_speed`, `min_frames` long or more.
std::vector<Contact> DetectContacts(const rig::Clip& clip, const Character& c, R left, R right, double max_height, double max_speed,
                                    int min_frames, bool hand) {
  const Eigen::Matrix3d k = CanonicalAxes(c);
  const int n = clip.num_frames();
  std::vector<Eigen::Isometry3d> w(c.skeleton.joints.size());
  std::vector<std::array<Eigen::Vector3d, 2>> tip(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    rig::ComputeWorldTransforms(c.skeleton, clip.poses[static_cast<size_t>(f)], w);
    tip[static_cast<size_t>(f)] = {k * RolePosition(c, w, left), k * RolePosition(c, w, right)};
  }
  std::vector<Contact> out;
  for (int side = 0; side < 2; ++side) {
    int begin = -1;
    for (int f = 0; f <= n; ++f) {
      bool contact = false;
      if (f < n) {
        const Eigen::Vector3d& p = tip[static_cast<size_t>(f)][static_cast<size_t>(side)];
        const double speed = f > 0 ? (p - tip[static_cast<size_t>(f - 1)][static_cast<size_t>(side)]).norm() * clip.frame_rate_hz() : 0;
        contact = p.y() < max_height && speed < max_speed;
      }
      if (contact && begin < 0) begin = f;
      if (!contact && begin >= 0) {
        if (f - begin >= min_frames) out.push_back({side, begin, f, hand});
        begin = -1;
      }
    }
  }
  return out;
}

}  // namespace

std::vector<Contact> DetectFootContacts(const rig::Clip& clip, const Character& c, const FootLockOptions& o) {
  const double height = StandingHeight(c);
  return DetectContacts(clip, c, R::kLeftToe, R::kRightToe, o.height_fraction * height, o.speed_fraction * height, o.min_frames, false);
}

std::vector<Contact> DetectHandContacts(const rig::Clip& clip, const Character& c, const FootLockOptions& o) {
  const double height = StandingHeight(c);
  return DetectContacts(clip, c, R::kLeftHandTip, R::kRightHandTip, std::numeric_limits<double>::infinity(), o.hand_speed_fraction * height,
                        o.min_frames, true);
}

void LockContacts(const std::vector<Contact>& contacts, const Character& target, const FootLockOptions& o, rig::Clip* clip) {
  const rig::Skeleton& s = target.skeleton;
  const int n = clip->num_frames();
  std::vector<Eigen::Isometry3d> w(s.joints.size());
  for (const Contact& c : contacts) {
    // The limb's three joints (hip, knee, ankle; or shoulder, elbow, wrist) and its tip.
    const bool left = c.side == 0;
    const R roles[2][4] = {{left ? R::kLeftHip : R::kRightHip, left ? R::kLeftKnee : R::kRightKnee, left ? R::kLeftAnkle : R::kRightAnkle,
                            left ? R::kLeftToe : R::kRightToe},
                           {left ? R::kLeftShoulder : R::kRightShoulder, left ? R::kLeftElbow : R::kRightElbow,
                            left ? R::kLeftWrist : R::kRightWrist, left ? R::kLeftHandTip : R::kRightHandTip}};
    const R* limb = roles[c.hand ? 1 : 0];
    const int hip = target.roles[static_cast<size_t>(limb[0])].joint;
    const int knee = target.roles[static_cast<size_t>(limb[1])].joint;
    const int ankle = target.roles[static_cast<size_t>(limb[2])].joint;
    const R toe = limb[3];
    // A limb the IK can work on: three distinct joints, each below the last.
    auto below = [&](int a, int j) {
      for (j = s.joints[static_cast<size_t>(j)].parent; j >= 0; j = s.joints[static_cast<size_t>(j)].parent) {
        if (j == a) return true;
      }
      return false;
    };
    if (hip <= 0 || !below(hip, knee) || !below(knee, ankle) || c.begin >= n) continue;
    // The toe is what rests on the ground (the contact is found on it; the heel may lift while
    // it stays), the hand tip what holds: the pin is the tip's place as the contact begins,
    // reached by moving the ankle (wrist) with the foot's (hand's) orientation unchanged.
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
