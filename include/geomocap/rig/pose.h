// A pose of a skeleton and a clip of poses over time: the output of IK and the input of the
// exporters (DESIGN.md: "RigPose" and "Clip").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::rig {

// Local (parent-relative) joint state for one instant.
//
// Per-joint translations: most rigs only translate the root, and the other joints sit at their
// rest offsets. Some captures (Bandai-Namco's files carry 6 channels on every joint) animate
// every joint's translation too; those values REPLACE the rest offset, as the BVH convention
// says for position channels. Such poses carry `local_translations`, one per joint; poses of
// rigs without them leave it empty, which costs nothing per frame.
struct Pose {
  // Position of the root joint's origin in the world frame, file units. For BVH it is the
  // root's position channels, which replace the root OFFSET; the OFFSET itself when the root
  // has no position channels.
  Eigen::Vector3d root_translation = Eigen::Vector3d::Zero();

  // One unit quaternion per joint: rotates vectors from the joint's frame into its parent's
  // frame (the world frame for the root). Compare them sign-agnostically: q and -q are equal.
  std::vector<Eigen::Quaterniond> local_rotations;

  // Empty (every non-root joint at its rest offset), or one per joint: the joint's origin in
  // its parent's frame, file units. Entry 0 mirrors root_translation; forward kinematics reads
  // root_translation for the root either way.
  std::vector<Eigen::Vector3d> local_translations;
};

// The rest pose: identity rotations, the root at its rest offset, no per-joint translations.
Pose RestPose(const Skeleton& skeleton);

// Ok, or InvalidArgument naming the joint: wrong array sizes for `skeleton`, a non-finite
// value, or a rotation whose norm is not 1 within 1e-6.
Status ValidatePose(const Skeleton& skeleton, const Pose& pose);

// Poses sampled at a constant rate.
struct Clip {
  Skeleton skeleton;
  double frame_time_s = 1.0 / 30;  // seconds between consecutive poses, > 0
  std::vector<Pose> poses;         // poses[k] is at time k * frame_time_s
  // Empty, or how much each frame's joint rests on observation, in [0, 1] (1: the points
  // that place it seen in both views; 0: nothing seen, the pose only held or guessed), frame
  // by frame, num_joints a frame. Exporters keep it beside the motion (glTF extras, a CSV
  // sidecar) so that cleanup tools can weight frames.
  std::vector<float> confidence;

  int num_frames() const { return static_cast<int>(poses.size()); }
  double frame_rate_hz() const { return 1.0 / frame_time_s; }
  // Time of the last pose, seconds; 0 for a clip with fewer than two poses.
  double duration_s() const { return poses.size() < 2 ? 0.0 : static_cast<double>(poses.size() - 1) * frame_time_s; }

  float confidence_at(int frame, int joint) const {
    return confidence[static_cast<size_t>(frame) * skeleton.joints.size() + static_cast<size_t>(joint)];
  }

  // Ok, or InvalidArgument: an invalid skeleton, a frame time that is not finite and positive,
  // the first invalid pose ("frame 12: joint 3 'LeftKnee': ..."), or a confidence table of the
  // wrong size or with a value outside [0, 1].
  Status Validate() const;
};

}  // namespace geomocap::rig
