// Forward kinematics and clip sampling: the two per-frame operations every later stage (IK
// residuals, retargeting, export checks, evaluation) runs on a skeleton.
//
// Both follow ozz-animation's job shape: the caller owns and sizes the output once, and the
// per-frame call allocates nothing (tests/rig/kinematics_test.cc counts allocations to prove it).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>

#include "geomocap/rig/pose.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::rig {

// World transform of every joint: world[j] maps joint j's frame to the world frame (file
// units), so world[j].translation() is the joint's world position and world[j] * end_site is
// its End Site's. world[0] = T(root_translation) * R_0 and, for a child,
// world[j] = world[parent] * T(t_j) * R_j with t_j the pose's local translation if it has one,
// else the rest offset.
//
// Returns false, writing nothing, when the sizes disagree (pose arrays or `world` not sized for
// `skeleton`): a contract violation, not a data error. Expects a skeleton that passed
// Validate(). Allocates nothing.
bool ComputeWorldTransforms(const Skeleton& skeleton, const Pose& pose, std::span<Eigen::Isometry3d> world);

// The pose of `clip` at `time_s` seconds after its first frame, clamped to the first and last
// frames. Rotations are slerped along the shortest arc (q and -q give the same result, so the
// sign flips common in converted mocap do not make a joint spin the long way round); the root
// translation and any per-joint translations are interpolated linearly. `out` gets per-joint
// translations when either bracketing pose has them.
//
// Returns false, leaving `out` unchanged, when `out` is null, the clip has no poses, the time
// is NaN, or a bracketing pose is not sized for the skeleton. Allocates nothing once `out`'s
// arrays have the skeleton's size (e.g. after the first call, or from RestPose()).
bool SampleClip(const Clip& clip, double time_s, Pose* out);

}  // namespace geomocap::rig
