// 3D inverse kinematics on a rig (thesis 4.2 in 3D; issue "two-view 3D"): the root's translation
// and rotation and every joint's Euler angles (in the joint's own rotation order) such that
// chosen joints or End Sites reach 3D targets, within the rig's joint limits.
//
// Minimises over q = (root translation t, root angles, joint angles):
//   sum_m w_m |FK(q)_m - target_m|^2                       targets (hands, feet, head...)
//   + smooth_weight * |q - q_previous|^2                   temporal smoothness (warm start)
//   + rest_weight   * |joint angles|^2                     a weak pull toward the rest pose
// subject to limits_lo <= joint angles <= limits_hi (Ceres bounds; a [0, 0] axis is locked).
// Ceres is private to this module (pimpl); the Jacobian of forward kinematics is analytic (a
// joint axis crossed with the lever arm), the locked axes of the limits are held constant.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::ik {

struct Target {
  int joint = -1;         // skeleton joint index
  bool end_site = false;  // the joint's End Site instead of its origin
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, the skeleton's units
  double weight = 1;      // > 0; e.g. the labeller's confidence
  // A further point in the joint's frame added to it (skeleton units): e.g. the body's centre
  // of gravity a little above the hips.
  Eigen::Vector3d local_point = Eigen::Vector3d::Zero();
  // Per world axis, >= 0, multiplying `weight`: (1, 1, 0) leaves the depth of a point seen by
  // one frontal camera free, to the priors.
  Eigen::Vector3d axis_weights = Eigen::Vector3d::Ones();
};

class Solver {
 public:
  // The most joints the solver poses. Its work per iteration grows with the cube of the joints
  // (dense normal equations over 3 + 3 n unknowns): 22 joints take milliseconds a frame, 122
  // about 2 s, 222 about 11 s. Bounding the joints (and the iterations, Options) bounds the work
  // of a frame; larger rigs are refused up front (Pose3dRunner::Create) instead of hanging.
  static constexpr int kMaxJoints = 128;

  struct Options {
    int max_iterations = 100;
    // Weights of squared radians (and root units) against squared target distances in the
    // skeleton's units: 1e-5 makes a 1 radian change cost as much as a 3 mm miss in metres.
    double smooth_weight = 1e-5;  // toward the warm start
    double rest_weight = 1e-6;    // toward zero joint angles
    double function_tolerance = 1e-10;
    // RMS target miss (skeleton units) above which a second solve starts from the neutral pose
    // (joints mid-range) and the better is kept: a bounded solve can stop in a local minimum.
    double restart_residual = 0.005;
    // Per joint, a multiplier of rest_weight (RigDefinition::stiffness); empty: 1 for every joint.
    std::vector<double> stiffness;
    // Polled after every solver iteration (a Ceres IterationCallback): true stops the solve,
    // and Solve() returns Cancelled with the pose untouched. So a frame of a large rig, whose
    // iterations take long, still stops within one iteration of Ctrl-C. Empty: never.
    std::function<bool()> cancelled;
    bool IsValid(std::string* error) const;
  };
  struct Summary {
    bool converged = false;
    double residual = -1;  // RMS distance of the targets after solving, skeleton units
    int iterations = 0;
    std::string message;   // Ceres' termination message
    // Per joint, the solved Euler angles by axis (radians) in its rotation order: within the
    // limits (a rotation has two Euler triples; this is the one the limits were applied to).
    std::vector<Eigen::Vector3d> angles_rad;
  };

  // `limits` parallel to the skeleton's joints (RigDefinition::limits); the root's are ignored.
  Solver(const rig::Skeleton& skeleton, std::vector<rig::JointLimits> limits, const Options& options);
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;

  // InvalidArgument naming the problem: invalid options, more than kMaxJoints joints, limits not
  // parallel to the joints, a target's joint out of range or without End Site, a non-finite
  // target or weight.
  Status Validate() const;

  // `pose`: the warm start in (sized for the skeleton; its rotations are read as Euler angles in
  // each joint's order), the result out, every joint within its limits. Cancelled (the pose as
  // it came in) when Options::cancelled said so.
  Status Solve(std::span<const Target> targets, rig::Pose* pose, Summary* summary);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whether `q` (a joint's local rotation in `order`) lies within `limits` up to `tolerance_deg`:
// true when either of its two Euler triples, each angle unwrapped into the range, is inside.
// Independent of the solver's parameters, so it checks what an exporter will write.
bool WithinLimits(const Eigen::Quaterniond& q, rig::RotationOrder order, const rig::JointLimits& limits, double tolerance_deg = 1e-3);


}  // namespace geomocap::ik
