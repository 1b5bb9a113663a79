#include "geomocap/ik/solver.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include <ceres/ceres.h>
#include <Eigen/Geometry>

namespace geomocap::ik {
namespace {

constexpr double kPi = std::numbers::pi;

// q = (root translation 3, root angles 3, then 3 angles per joint from joint 1 on).
int NumParams(const rig::Skeleton& s) { return 3 + 3 * s.num_joints(); }

// The targets with an analytic Jacobian: for an angle of joint j about its k-th listed axis,
// d p / d angle = a x (p - o_j), with a that axis in world coordinates (the parent's rotation
// times the rotations listed before it) and o_j the joint's origin; the root translation moves
// every point one for one. Much cheaper than differentiating forward kinematics with jets.
class TargetCost : public ceres::CostFunction {
 public:
  TargetCost(const rig::Skeleton* skeleton, std::vector<Target> targets) : skeleton_(skeleton), targets_(std::move(targets)) {
    set_num_residuals(static_cast<int>(3 * targets_.size()));
    mutable_parameter_block_sizes()->push_back(NumParams(*skeleton));
    const size_t n = skeleton_->joints.size();
    rot_.resize(n);
    pos_.resize(n);
    axes_.resize(3 * n);
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* q = params[0];
    const rig::Skeleton& s = *skeleton_;
    const int n = s.num_joints();
    for (int j = 0; j < n; ++j) {
      const rig::Joint& joint = s.joints[static_cast<size_t>(j)];
      const Eigen::Quaterniond parent = joint.parent < 0 ? Eigen::Quaterniond::Identity() : rot_[static_cast<size_t>(joint.parent)];
      pos_[static_cast<size_t>(j)] = joint.parent < 0 ? Eigen::Vector3d(q[0], q[1], q[2])
                                                      : Eigen::Vector3d(pos_[static_cast<size_t>(joint.parent)] + parent * joint.rest_offset);
      // Listed axes in order, each after the ones before it.
      const std::array<int, 3> ax = rig::RotationAxes(joint.rotation_order);
      Eigen::Quaterniond r = parent;
      for (const int a : ax) {
        axes_[static_cast<size_t>(3 * j + a)] = r * Eigen::Vector3d::Unit(a);
        r = r * Eigen::Quaterniond(Eigen::AngleAxisd(q[3 + 3 * j + a], Eigen::Vector3d::Unit(a)));
      }
      rot_[static_cast<size_t>(j)] = r;
    }
    const int np = NumParams(s);
    if (jacobians != nullptr && jacobians[0] != nullptr) std::fill(jacobians[0], jacobians[0] + 3 * targets_.size() * static_cast<size_t>(np), 0.0);
    for (size_t m = 0; m < targets_.size(); ++m) {
      const Target& t = targets_[m];
      const size_t tj = static_cast<size_t>(t.joint);
      Eigen::Vector3d local = t.local_point;
      if (t.end_site) local += *s.joints[tj].end_site;
      const Eigen::Vector3d p = pos_[tj] + rot_[tj] * local;
      const Eigen::Vector3d w = (t.weight * t.axis_weights).cwiseSqrt();
      for (int k = 0; k < 3; ++k) residuals[3 * m + static_cast<size_t>(k)] = w[k] * (p[k] - t.position[k]);
      if (jacobians == nullptr || jacobians[0] == nullptr) continue;
      double* row[3] = {jacobians[0] + (3 * m) * static_cast<size_t>(np), jacobians[0] + (3 * m + 1) * static_cast<size_t>(np),
                        jacobians[0] + (3 * m + 2) * static_cast<size_t>(np)};
      for (int k = 0; k < 3; ++k) row[k][k] = w[k];  // root translation
      for (int j = t.joint; j >= 0; j = s.joints[static_cast<size_t>(j)].parent) {
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3d d = axes_[static_cast<size_t>(3 * j + k)].cross(p - pos_[static_cast<size_t>(j)]);
          const size_t col = static_cast<size_t>(3 + 3 * j + k);
          row[0][col] = w[0] * d.x(), row[1][col] = w[1] * d.y(), row[2][col] = w[2] * d.z();
        }
      }
    }
    return true;
  }

 private:
  const rig::Skeleton* skeleton_;
  std::vector<Target> targets_;
  // Scratch for forward kinematics (Ceres evaluates one cost at a time when single-threaded).
  mutable std::vector<Eigen::Quaterniond> rot_;
  mutable std::vector<Eigen::Vector3d> pos_, axes_;
};

// The priors, linear, with their constant Jacobian: per parameter, smooth * (q - previous)^2 +
// rest * q^2 is one square, (smooth + rest) * (q - m)^2 with m = smooth * previous / (smooth +
// rest), up to a constant. One residual per parameter keeps the dense Jacobian small (its
// normal equations are most of an iteration's cost).
class PriorCost : public ceres::CostFunction {
 public:
  // `smooth`, `rest`: weights per parameter (squared); the root's six take no rest weight.
  PriorCost(const std::vector<double>& previous, double smooth, const std::vector<double>& rest) : n_(static_cast<int>(previous.size())) {
    set_num_residuals(n_);
    mutable_parameter_block_sizes()->push_back(n_);
    scale_.resize(previous.size());
    centre_.resize(previous.size());
    for (size_t i = 0; i < previous.size(); ++i) {
      const double w = smooth + rest[i];
      scale_[i] = std::sqrt(w);
      centre_[i] = w > 0 ? smooth * previous[i] / w : 0.0;
    }
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* q = params[0];
    for (int i = 0; i < n_; ++i) residuals[i] = scale_[static_cast<size_t>(i)] * (q[i] - centre_[static_cast<size_t>(i)]);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      double* jac = jacobians[0];
      std::fill(jac, jac + static_cast<size_t>(n_) * static_cast<size_t>(n_), 0.0);
      for (int i = 0; i < n_; ++i) jac[static_cast<size_t>(i) * static_cast<size_t>(n_) + static_cast<size_t>(i)] = scale_[static_cast<size_t>(i)];
    }
    return true;
  }

 private:
  int n_;
  std::vector<double> scale_, centre_;
};

}  // namespace


bool WithinLimits(const Eigen::Quaterniond& q, rig::RotationOrder order, const rig::JointLimits& limits, double tolerance_deg) {
  const Eigen::Vector3d e = rig::QuaternionToEuler(q, order);
  const std::array<int, 3> ax = rig::RotationAxes(order);
  // The other triple of the same rotation, by listed order (a0 + pi, pi - a1, a2 + pi).
  Eigen::Vector3d other = e;
  other[ax[0]] += kPi, other[ax[1]] = kPi - e[ax[1]], other[ax[2]] += kPi;
  auto inside = [&](const Eigen::Vector3d& c) {
    for (int k = 0; k < 3; ++k) {
      const double lo = (limits.min_deg[k] - tolerance_deg) * kPi / 180, hi = (limits.max_deg[k] + tolerance_deg) * kPi / 180;
      // The copy of the angle nearest the range's middle.
      const double v = c[k] + 2 * kPi * std::round(((lo + hi) / 2 - c[k]) / (2 * kPi));
      if (v < lo || v > hi) return false;
    }
    return true;
  };
  if (inside(e) || inside(other)) return true;
  // Near gimbal lock (the middle angle at +-90 degrees) the first and third angles trade off
  // and the decomposition returns one arbitrary split: try the others, keeping those that are
  // still the same rotation within 0.1 degree.
  if (std::abs(std::cos(e[ax[1]])) < 0.02) {
    const Eigen::Quaterniond target = q.normalized();
    auto near_middle = [&](int k, double v) {
      const double mid = (limits.min_deg[k] + limits.max_deg[k]) * kPi / 360;
      return v + 2 * kPi * std::round((mid - v) / (2 * kPi));
    };
    const int first = ax[0], last = ax[2];
    const double a0 = near_middle(first, e[first]), a2 = near_middle(last, e[last]);
    const double tol = tolerance_deg * kPi / 180;
    const double lo0 = limits.min_deg[first] * kPi / 180 - tol, hi0 = limits.max_deg[first] * kPi / 180 + tol;
    const double lo2 = limits.min_deg[last] * kPi / 180 - tol, hi2 = limits.max_deg[last] * kPi / 180 + tol;
    for (double sign : {1.0, -1.0}) {
      // Shift the first angle by t and the last by sign * t; both stay in range for t in:
      const double t_lo = std::max(lo0 - a0, sign > 0 ? lo2 - a2 : a2 - hi2);
      const double t_hi = std::min(hi0 - a0, sign > 0 ? hi2 - a2 : a2 - lo2);
      if (t_lo > t_hi) continue;
      const double t = std::clamp(0.0, t_lo, t_hi);
      Eigen::Vector3d c = e;
      c[first] = a0 + t, c[last] = a2 + sign * t;
      if (inside(c) && rig::EulerToQuaternion(c, order).angularDistance(target) <= 0.1 * kPi / 180) return true;
    }
  }
  return false;
}

bool Solver::Options::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (max_iterations < 1 || max_iterations > 10000) return fail("max_iterations must be in [1, 10000]");
  if (!(smooth_weight >= 0 && std::isfinite(smooth_weight))) return fail("smooth_weight must be >= 0");
  if (!(rest_weight >= 0 && std::isfinite(rest_weight))) return fail("rest_weight must be >= 0");
  if (!(function_tolerance > 0 && function_tolerance < 1)) return fail("function_tolerance must be in (0, 1)");
  if (!(restart_residual > 0) || !std::isfinite(restart_residual)) return fail("restart_residual must be positive");
  for (double s : stiffness) {
    if (!(s >= 0 && std::isfinite(s))) return fail("stiffness must be finite and >= 0");
  }
  return true;
}

struct Solver::Impl {
  rig::Skeleton skeleton;
  std::vector<rig::JointLimits> limits;
  Options options;
  std::vector<double> q, previous;
};

Solver::Solver(const rig::Skeleton& skeleton, std::vector<rig::JointLimits> limits, const Options& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->skeleton = skeleton;
  impl_->limits = std::move(limits);
  impl_->options = options;
}
Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

Status Solver::Validate() const {
  std::string why;
  if (!impl_->options.IsValid(&why)) return InvalidArgumentError("IK options: " + why);
  GEOMOCAP_RETURN_IF_ERROR(impl_->skeleton.Validate());
  if (impl_->skeleton.num_joints() > kMaxJoints) {
    return InvalidArgumentError("IK: " + std::to_string(impl_->skeleton.num_joints()) + " joints, more than the " + std::to_string(kMaxJoints) +
                                " it poses");
  }
  if (!impl_->options.stiffness.empty() && impl_->options.stiffness.size() != impl_->skeleton.joints.size()) {
    return InvalidArgumentError("IK: " + std::to_string(impl_->options.stiffness.size()) + " stiffness values for " +
                                std::to_string(impl_->skeleton.joints.size()) + " joints");
  }
  if (impl_->limits.size() != impl_->skeleton.joints.size()) {
    return InvalidArgumentError("IK: " + std::to_string(impl_->limits.size()) + " joint limits for " +
                                std::to_string(impl_->skeleton.joints.size()) + " joints");
  }
  return Status::Ok();
}

Status Solver::Solve(std::span<const Target> targets, rig::Pose* pose, Summary* summary) {
  GEOMOCAP_RETURN_IF_ERROR(Validate());
  const rig::Skeleton& s = impl_->skeleton;
  const int n = s.num_joints();
  GEOMOCAP_RETURN_IF_ERROR(rig::ValidatePose(s, *pose));
  for (size_t m = 0; m < targets.size(); ++m) {
    const Target& t = targets[m];
    const std::string where = "IK target " + std::to_string(m);
    if (t.joint < 0 || t.joint >= n) return InvalidArgumentError(where + ": joint " + std::to_string(t.joint) + " is not in the skeleton");
    if (t.end_site && !s.joints[static_cast<size_t>(t.joint)].end_site) {
      return InvalidArgumentError(where + ": joint '" + s.joints[static_cast<size_t>(t.joint)].name + "' has no End Site");
    }
    if (!t.position.allFinite() || !t.local_point.allFinite() || !(t.weight > 0) || !std::isfinite(t.weight)) {
      return InvalidArgumentError(where + ": position, local point and weight must be finite, the weight positive");
    }
    if (!t.axis_weights.allFinite() || (t.axis_weights.array() < 0).any()) {
      return InvalidArgumentError(where + ": axis weights must be finite and >= 0");
    }
  }
  // The warm start as parameters; joint angles clamped into their limits first.
  std::vector<double>& q = impl_->q;
  q.assign(static_cast<size_t>(NumParams(s)), 0.0);
  for (int k = 0; k < 3; ++k) q[static_cast<size_t>(k)] = pose->root_translation[k];
  // Decomposed again rather than kept from the last solve: the nudge off the ends of the ranges
  // below is what keeps a warm solve short (measured: 7 iterations instead of 69 in
  // bench/ik_bench when straight limbs start at their bounds).
  for (int j = 0; j < n; ++j) {
    const rig::Joint& joint = s.joints[static_cast<size_t>(j)];
    const Eigen::Vector3d e = rig::QuaternionToEuler(pose->local_rotations[static_cast<size_t>(j)], joint.rotation_order);
    for (int k = 0; k < 3; ++k) {
      double v = e[k];
      if (j > 0) {
        const rig::JointLimits& l = impl_->limits[static_cast<size_t>(j)];
        const double lo = l.min_deg[k] * kPi / 180, hi = l.max_deg[k] * kPi / 180;
        v = std::clamp(v, lo, hi);
        // A hinge at the end of its range is a straight limb, where moving the joint does not
        // move the tip toward the anchor to first order (a zero gradient): start a little
        // inside. The rest pose's elbows and knees sit there.
        const double inside = 0.05 * (hi - lo);
        if (hi > lo) v = std::clamp(v, lo + inside, hi - inside);
      }
      q[static_cast<size_t>(3 + 3 * j + k)] = v;
    }
  }
  impl_->previous = q;

  // What both runs share: the rest weights by stiffness, and the locked axes ([0, 0]: a
  // hinge's other axes, the tips), which are constants of the problem, not tight bounds: boxes
  // of zero width slow the bounded trust region to a crawl.
  std::vector<double> rest(q.size(), 0.0);
  std::vector<int> locked;
  for (int j = 1; j < n; ++j) {
    const double stiffness = impl_->options.stiffness.empty() ? 1.0 : impl_->options.stiffness[static_cast<size_t>(j)];
    const rig::JointLimits& l = impl_->limits[static_cast<size_t>(j)];
    for (int k = 0; k < 3; ++k) {
      rest[static_cast<size_t>(3 + 3 * j + k)] = impl_->options.rest_weight * stiffness;
      if (l.max_deg[k] - l.min_deg[k] < 1e-9) locked.push_back(3 + 3 * j + k);
    }
  }
  // Ctrl-C between iterations: Ceres stops the solve (USER_FAILURE) and the pose stays as it was.
  struct Cancel : ceres::IterationCallback {
    const std::function<bool()>* cancelled = nullptr;
    bool stopped = false;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
      stopped = stopped || (*cancelled)();
      return stopped ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
    }
  } cancel;
  cancel.cancelled = &impl_->options.cancelled;
  // One Ceres run from the parameters in `x`; returns the final cost.
  auto run = [&](std::vector<double>& x, ceres::Solver::Summary* cs) {
    ceres::Problem problem;
    if (!targets.empty()) {
      problem.AddResidualBlock(new TargetCost(&s, std::vector<Target>(targets.begin(), targets.end())), nullptr, x.data());
    }
    problem.AddResidualBlock(new PriorCost(impl_->previous, impl_->options.smooth_weight, rest), nullptr, x.data());
    if (!locked.empty()) problem.SetManifold(x.data(), new ceres::SubsetManifold(NumParams(s), locked));
    for (int j = 1; j < n; ++j) {
      const rig::JointLimits& l = impl_->limits[static_cast<size_t>(j)];
      for (int k = 0; k < 3; ++k) {
        if (l.max_deg[k] - l.min_deg[k] < 1e-9) continue;
        const int idx = 3 + 3 * j + k;
        problem.SetParameterLowerBound(x.data(), idx, l.min_deg[k] * kPi / 180);
        problem.SetParameterUpperBound(x.data(), idx, l.max_deg[k] * kPi / 180);
      }
    }
    ceres::Solver::Options so;
    so.max_num_iterations = impl_->options.max_iterations;
    so.function_tolerance = impl_->options.function_tolerance;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 69 unknowns: the normal equations are small
    so.logging_type = ceres::SILENT;
    so.num_threads = 1;
    if (impl_->options.cancelled) so.callbacks.push_back(&cancel);
    ceres::Solve(so, &problem, cs);
    return cs->final_cost;
  };
  const Status interrupted = CancelledError("IK: interrupted");
  ceres::Solver::Summary cs;
  double cost = run(q, &cs);
  if (cancel.stopped) return interrupted;
  // Bounded joints trap a solve in a local minimum now and then (a leg folded the wrong way
  // round a limit). When the targets are missed, solve once more from the neutral pose (every
  // joint mid-range, the root from the warm start) and keep the better of the two.
  if (!targets.empty() && std::sqrt(2 * cost / static_cast<double>(targets.size())) > impl_->options.restart_residual) {
    std::vector<double> neutral = q;
    for (int k = 0; k < 6; ++k) neutral[static_cast<size_t>(k)] = impl_->previous[static_cast<size_t>(k)];
    for (int j = 1; j < n; ++j) {
      const rig::JointLimits& l = impl_->limits[static_cast<size_t>(j)];
      for (int k = 0; k < 3; ++k) neutral[static_cast<size_t>(3 + 3 * j + k)] = (l.min_deg[k] + l.max_deg[k]) * kPi / 360;
    }
    ceres::Solver::Summary second;
    const double cost2 = run(neutral, &second);
    if (cancel.stopped) return interrupted;
    if (cost2 < cost) q = neutral, cs = second, cost = cost2;
  }

  // Back into the pose.
  for (int k = 0; k < 3; ++k) pose->root_translation[k] = q[static_cast<size_t>(k)];
  summary->angles_rad.resize(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d e(q[static_cast<size_t>(3 + 3 * j)], q[static_cast<size_t>(4 + 3 * j)], q[static_cast<size_t>(5 + 3 * j)]);
    pose->local_rotations[static_cast<size_t>(j)] = rig::EulerToQuaternion(e, s.joints[static_cast<size_t>(j)].rotation_order).normalized();
    summary->angles_rad[static_cast<size_t>(j)] = e;
  }
  summary->converged = cs.termination_type == ceres::CONVERGENCE;
  summary->iterations = static_cast<int>(cs.iterations.size());
  summary->message = cs.message;
  // RMS target distance, with the final parameters.
  double sum = 0;
  if (!targets.empty()) {
    std::vector<Target> unit(targets.begin(), targets.end());
    for (Target& t : unit) t.weight = 1, t.axis_weights = t.axis_weights.cwiseMin(1.0).cwiseSign();  // free axes stay free
    const TargetCost unweighted(&s, std::move(unit));
    std::vector<double> r(3 * targets.size());
    const double* params[] = {q.data()};
    unweighted.Evaluate(params, r.data(), nullptr);
    for (double v : r) sum += v * v;
    summary->residual = std::sqrt(sum / static_cast<double>(targets.size()));
  } else {
    summary->residual = 0;
  }
  return Status::Ok();
}

}  // namespace geomocap::ik
