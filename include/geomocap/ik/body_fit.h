// The rig fitted to what each camera sees (issue 21; thesis 4.2 in 3D, fitted in the images):
// the labelled 2D points in every view, the body inside the silhouette and covering it, the
// floor and locked feet, the pelvis facing a heading, within the rig's joint limits.
//
// Minimises over q = (root translation t, root rotation, joint Euler angles):
//   sum_v sum_k  w_k  rho(|pi_v(FK(q) tip_k) - x_vk| / s_v; label_scale)       labels in each image
//   + w_in  sum_v mean_i rho(max(0, kappa r_i - sd_v(pi_v(c_i(q))) / s_v); silhouette_scale)
//                                                     points on the capsule axes lie inside the mask
//   + w_cov sum_v mean_g rho(max(0, d(g, pi_v(body(q))) / s_v); silhouette_scale)
//                                                     the silhouette's samples g are covered by the body
//   + sum_m w_m |FK(q) p_m - t_m|^2 (per-axis weights)   3D targets: the floor, a locked foot
//   + w_f |f_xz(q) - f*|^2                             the pelvis's forward (+Z at rest) facing f*
//   + smooth |q - q_previous|^2 + rest sum_j stiffness_j |angles_j|^2
// subject to limits_lo <= joint angles <= limits_hi. pi_v is view v's affine camera, s_v its
// pixels per skeleton unit (so every image residual is in skeleton units), sd_v the
// silhouette's signed distance (> 0 inside), r_i a capsule's radius at the sample, d(g, body)
// the distance from g to the nearest projected capsule less its radius. rho(r; s) is Cauchy's
// loss s^2 log(1 + r^2 / s^2): quadratic near 0, so a label a few centimetres off pulls as a
// spring, and flat far out, so one label on a wrong spot (or a silhouette grown by a shadow)
// cannot throw a limb against the rest of the evidence. A label not seen is no residual: the
// limb then follows the silhouette and the priors, not a guess.
//
// Solved by Levenberg-Marquardt with analytic Jacobians (a joint axis crossed with its lever
// arm, through the camera and the distance field's gradient), the robust loss by reweighting
// at each linearisation, the bounds by projection with an active set; warm-started from the
// previous frame. No Ceres: the normal equations of ~46 unknowns are assembled per residual
// over its joint chain only and factored by Eigen (bench/ik_bench: body_fit).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomocap/core/status.h"
#include "geomocap/ik/body_model.h"
#include "geomocap/ik/solver.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::ik {

// One labelled point seen in one view: a point of the rig (a joint or its End Site, plus a
// local point) and where the view saw it.
struct ImageTarget {
  int joint = -1;
  bool end_site = false;
  Eigen::Vector3d local_point = Eigen::Vector3d::Zero();  // in the joint's frame, skeleton units
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();        // image pixels
  double weight = 1;                                      // > 0
};

// What one camera contributes to a frame.
struct ViewEvidence {
  AffineCamera camera;
  const SilhouetteField* silhouette = nullptr;  // not owned; null: no silhouette terms
  std::vector<ImageTarget> targets;
};

// A frame's whole evidence.
struct FitProblem {
  std::vector<ViewEvidence> views;
  std::vector<Target> targets;  // 3D targets (world, skeleton units)
  // The horizontal direction the pelvis should face (world, need not be unit) and the weight of
  // that wish; none: no heading term.
  std::optional<Eigen::Vector3d> facing;
  double facing_weight = 0;
};

class BodyFitter {
 public:
  struct Options {
    int max_iterations = 10;       // Levenberg-Marquardt iterations a frame (warm-started)
    int first_frame_iterations = 40;  // the first solve (and after Reset) starts from the rest pose
    double label_weight = 1;       // w_k multiplies each target's own weight
    double label_scale = 0.03;     // rho's scale for labels, fraction of body.height
    double inside_weight = 2;      // w_in
    double cover_weight = 2;       // w_cov
    double silhouette_scale = 0.03;  // rho's scale for both silhouette terms, fraction of the height
    double inside_depth = 0.8;     // kappa: an axis point wants this share of its radius inside
    int samples_per_capsule = 3;   // points on each capsule's axis for the inside term
    // Priors, per squared radian (and squared skeleton unit of the root), against squared
    // skeleton units of the residuals: as ik::Solver's.
    double smooth_weight = 1e-4;
    double rest_weight = 1e-5;
    double root_smooth_weight = 1e-3;  // the root's translation and rotation toward the previous frame
    std::vector<double> stiffness;     // per joint multiplier of rest_weight; empty: 1
    double function_tolerance = 1e-5;  // relative cost decrease that stops the iterations
    // Graduated non-convexity: the robust losses start this many times wider and halve each
    // iteration down to their scale, so that a far label still pulls at first (cold: the first
    // solve, from the rest pose; warm: every later frame).
    double cold_loss_widening = 16;
    double warm_loss_widening = 4;
    // Polled before every Levenberg-Marquardt iteration: true stops the solve, and Solve()
    // returns Cancelled with the pose as it came in, so Ctrl-C stops a capture inside the frame
    // (a cold first frame runs up to 2 x first_frame_iterations). Empty: never.
    std::function<bool()> cancelled;
    bool IsValid(std::string* error) const;
  };
  struct Summary {
    int iterations = 0;
    int rejected = 0;  // of those, steps that raised the cost (the damping was raised instead)
    double initial_cost = 0, final_cost = 0;
    // RMS distance of the labels from their points on the fitted body, skeleton units (image
    // residuals over each view's scale) and of the 3D targets; 0 without any.
    double label_rms = 0, target_rms = 0;
  };

  // `limits` parallel to the skeleton's joints; `body` on the same skeleton.
  BodyFitter(const rig::Skeleton& skeleton, std::vector<rig::JointLimits> limits, BodyModel body, const Options& options);
  ~BodyFitter();
  BodyFitter(BodyFitter&&) noexcept;
  BodyFitter& operator=(BodyFitter&&) noexcept;

  // InvalidArgument naming the problem: options, limits or stiffness not one per joint, a
  // capsule on no joint.
  Status Validate() const;

  // `pose`: the warm start in (its Euler angles unwrapped near the last solve's), the result
  // out, every joint within its limits. InvalidArgument for a target on no joint, a missing End
  // Site, non-finite values, a silhouette field that does not validate; Cancelled (the pose
  // untouched, the warm start of the next solve as before) when Options::cancelled said so.
  Status Solve(const FitProblem& problem, rig::Pose* pose, Summary* summary);

  // For tests of the analytic Jacobians: per parameter, the gradient of the cost at `pose` (the
  // robust losses at their own scale, the priors about `pose` itself) as the normal equations
  // hold it, and a central difference of the cost. Leaves the fitter's warm start alone.
  std::vector<std::pair<double, double>> GradientCheck(const FitProblem& problem, const rig::Pose& pose);
  // The next Solve is a first one again (first_frame_iterations, no smoothness prior).
  void Reset();

  // World frames of the last solved pose (for the quality measures and overlays).
  const JointFrames& frames() const;
  const BodyModel& body() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace geomocap::ik
