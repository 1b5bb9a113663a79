#include "geomocap/ik/body_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "body_fit_impl.h"

namespace geomocap::ik {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix3d ExpMap(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

}  // namespace

bool BodyFitter::Options::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (max_iterations < 1 || max_iterations > 1000) return fail("max_iterations must be in [1, 1000]");
  if (first_frame_iterations < 1 || first_frame_iterations > 1000) return fail("first_frame_iterations must be in [1, 1000]");
  for (double w : {label_weight, inside_weight, cover_weight, smooth_weight, rest_weight, root_smooth_weight}) {
    if (!(w >= 0 && std::isfinite(w))) return fail("weights must be finite and >= 0");
  }
  if (!(label_scale > 0 && silhouette_scale > 0)) return fail("label_scale and silhouette_scale must be positive");
  if (!(inside_depth >= 0 && inside_depth <= 2)) return fail("inside_depth must be in [0, 2]");
  if (samples_per_capsule < 1 || samples_per_capsule > 16) return fail("samples_per_capsule must be in [1, 16]");
  if (!(function_tolerance > 0 && function_tolerance < 1)) return fail("function_tolerance must be in (0, 1)");
  if (!(cold_loss_widening >= 1 && warm_loss_widening >= 1)) return fail("the loss widenings must be >= 1");
  for (double s : stiffness) {
    if (!(s >= 0 && std::isfinite(s))) return fail("stiffness must be finite and >= 0");
  }
  return true;
}

int BodyFitter::Impl::Minimise(const FitProblem& problem, State* at, int iterations, double widen, bool narrow, double* initial) {
  const int n = skeleton.num_joints();
  loss_scale = std::max(1.0, widen);
  double cost = Evaluate(problem, *at, true, nullptr);
  if (initial) *initial = cost;
  double lambda = 1e-3;
  int it = 0;
  for (; it < iterations; ++it) {
    if (stopped || (options.cancelled && options.cancelled())) {
      stopped = true;
      break;
    }
    if (narrow && loss_scale > 1) {
      // Narrow the losses a step each iteration; the cost is then another function.
      widen *= 0.5;
      loss_scale = std::max(1.0, widen);
      cost = Evaluate(problem, *at, true, nullptr);
    }
    // Active set: a bounded angle at its bound, pushed outward by the gradient, stays there.
    for (int j = 1; j < n; ++j) {
      for (int a = 0; a < 3; ++a) {
        const int q = param[static_cast<size_t>(j)][static_cast<size_t>(a)];
        if (q < 0) continue;
        const double v = at->angles[static_cast<size_t>(j)][a];
        const bool at_lo = v <= lo[static_cast<size_t>(q)] + 1e-12, at_hi = v >= hi[static_cast<size_t>(q)] - 1e-12;
        fixed[static_cast<size_t>(q)] = (at_lo && g[q] > 0) || (at_hi && g[q] < 0);
      }
    }
    system = h;
    rhs = -g;
    for (int q = 0; q < num_params; ++q) {
      system(q, q) += lambda * std::max(h(q, q), 1e-9) + 1e-12;
      if (fixed[static_cast<size_t>(q)]) {
        system.row(q).setZero();
        system.col(q).setZero();
        system(q, q) = 1;
        rhs[q] = 0;
      }
    }
    delta = system.ldlt().solve(rhs);
    if (!delta.allFinite()) break;
    Step(*at, delta, &trial);
    const double trial_cost = Evaluate(problem, trial, false, nullptr);
    if (trial_cost < cost) {
      const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
      std::swap(*at, trial);
      cost = Evaluate(problem, *at, true, nullptr);
      lambda = std::max(lambda * 0.3, 1e-7);
      if (decrease < options.function_tolerance && (!narrow || loss_scale == 1)) {
        ++it;
        break;
      }
    } else {
      ++rejected;
      lambda *= 10;
      if (lambda > 1e6) {
        ++it;
        break;
      }
    }
  }
  return it;
}

void BodyFitter::Impl::Step(const State& from, const Eigen::VectorXd& d, State* to) const {
  to->t = from.t + d.segment<3>(0);
  to->r = ExpMap(d.segment<3>(3)) * from.r;
  to->angles = from.angles;
  for (size_t j = 1; j < param.size(); ++j) {
    for (int a = 0; a < 3; ++a) {
      const int q = param[j][static_cast<size_t>(a)];
      if (q < 0) continue;
      to->angles[j][a] = std::clamp(from.angles[j][a] + d[q], lo[static_cast<size_t>(q)], hi[static_cast<size_t>(q)]);
    }
  }
}

BodyFitter::BodyFitter(const rig::Skeleton& skeleton, std::vector<rig::JointLimits> limits, BodyModel body, const Options& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.skeleton = skeleton;
  m.limits = std::move(limits);
  m.body = std::move(body);
  m.options = options;
  const size_t n = skeleton.joints.size();
  m.param.assign(n, {-1, -1, -1});
  m.lo.assign(6, -std::numeric_limits<double>::infinity());
  m.hi.assign(6, std::numeric_limits<double>::infinity());
  m.rest_w.assign(6, 0.0);
  if (m.limits.size() == n) {
    for (size_t j = 1; j < n; ++j) {
      const double stiffness = options.stiffness.size() == n ? options.stiffness[j] : 1.0;
      for (int a = 0; a < 3; ++a) {
        const double lo = m.limits[j].min_deg[a] * kPi / 180, hi = m.limits[j].max_deg[a] * kPi / 180;
        if (hi - lo < 1e-9) continue;
        m.param[j][static_cast<size_t>(a)] = m.num_params++;
        m.lo.push_back(lo);
        m.hi.push_back(hi);
        m.rest_w.push_back(options.rest_weight * stiffness);
      }
    }
  }
  m.chain.assign(n, {});
  for (size_t j = 1; j < n; ++j) {
    std::vector<int> c;
    for (int i = static_cast<int>(j); i > 0; i = skeleton.joints[static_cast<size_t>(i)].parent) c.push_back(i);
    std::reverse(c.begin(), c.end());
    m.chain[j] = std::move(c);
  }
  m.frames.position.assign(n, Eigen::Vector3d::Zero());
  m.frames.rotation.assign(n, Eigen::Matrix3d::Identity());
  m.axes.assign(n, {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()});
  for (Impl::State* st : {&m.x, &m.trial, &m.previous}) st->angles.assign(n, Eigen::Vector3d::Zero());
  m.h.setZero(m.num_params, m.num_params);
  m.system.setZero(m.num_params, m.num_params);
  m.g.setZero(m.num_params);
  m.delta.setZero(m.num_params);
  m.rhs.setZero(m.num_params);
  m.fixed.assign(static_cast<size_t>(m.num_params), 0);
}

BodyFitter::~BodyFitter() = default;
BodyFitter::BodyFitter(BodyFitter&&) noexcept = default;
BodyFitter& BodyFitter::operator=(BodyFitter&&) noexcept = default;

Status BodyFitter::Validate() const {
  const Impl& m = *impl_;
  std::string why;
  if (!m.options.IsValid(&why)) return InvalidArgumentError("body fit options: " + why);
  GEOMOCAP_RETURN_IF_ERROR(m.skeleton.Validate());
  const size_t n = m.skeleton.joints.size();
  if (m.limits.size() != n) return InvalidArgumentError("body fit: " + std::to_string(m.limits.size()) + " joint limits for " + std::to_string(n) + " joints");
  if (!m.options.stiffness.empty() && m.options.stiffness.size() != n) {
    return InvalidArgumentError("body fit: " + std::to_string(m.options.stiffness.size()) + " stiffness values for " + std::to_string(n) + " joints");
  }
  if (!(m.body.height > 0)) return InvalidArgumentError("body fit: the body model's height must be positive");
  for (size_t c = 0; c < m.body.capsules.size(); ++c) {
    if (m.body.capsules[c].joint < 0 || m.body.capsules[c].joint >= static_cast<int>(n)) {
      return InvalidArgumentError("body fit: capsule " + std::to_string(c) + " is on no joint");
    }
  }
  return Status::Ok();
}

void BodyFitter::Reset() { impl_->started = false; }

std::vector<std::pair<double, double>> BodyFitter::GradientCheck(const FitProblem& problem, const rig::Pose& pose) {
  Impl& m = *impl_;
  Impl::State x;
  x.t = pose.root_translation;
  x.r = pose.local_rotations[0].toRotationMatrix();
  x.angles.resize(m.skeleton.joints.size());
  for (size_t j = 1; j < m.skeleton.joints.size(); ++j) x.angles[j] = rig::QuaternionToEuler(pose.local_rotations[j], m.skeleton.joints[j].rotation_order);
  const Impl::State saved = m.previous;
  m.previous = x;
  m.loss_scale = 1;
  m.Evaluate(problem, x, true, nullptr);
  const Eigen::VectorXd g = m.g;
  std::vector<std::pair<double, double>> out;
  for (int q = 0; q < m.num_params; ++q) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(m.num_params);
    const double eps = 1e-6;
    d[q] = eps;
    Impl::State a, b;
    m.Step(x, d, &a);
    d[q] = -eps;
    m.Step(x, d, &b);
    const double ca = m.Evaluate(problem, a, false, nullptr), cb = m.Evaluate(problem, b, false, nullptr);
    out.emplace_back(2 * g[q], (ca - cb) / (2 * eps));
  }
  m.previous = saved;
  return out;
}
const JointFrames& BodyFitter::frames() const { return impl_->frames; }
const BodyModel& BodyFitter::body() const { return impl_->body; }

Status BodyFitter::Solve(const FitProblem& problem, rig::Pose* pose, Summary* summary) {
  GEOMOCAP_RETURN_IF_ERROR(Validate());
  Impl& m = *impl_;
  const rig::Skeleton& s = m.skeleton;
  const int n = s.num_joints();
  GEOMOCAP_RETURN_IF_ERROR(rig::ValidatePose(s, *pose));
  auto check_joint = [&](int joint, bool end_site, const std::string& where) -> Status {
    if (joint < 0 || joint >= n) return InvalidArgumentError(where + ": joint " + std::to_string(joint) + " is not in the skeleton");
    if (end_site && !s.joints[static_cast<size_t>(joint)].end_site) {
      return InvalidArgumentError(where + ": joint '" + s.joints[static_cast<size_t>(joint)].name + "' has no End Site");
    }
    return Status::Ok();
  };
  for (size_t v = 0; v < problem.views.size(); ++v) {
    const ViewEvidence& view = problem.views[v];
    const std::string where = "body fit view " + std::to_string(v);
    if (!view.camera.a.allFinite() || !view.camera.b.allFinite() || !(view.camera.PixelsPerUnit() > 0)) {
      return InvalidArgumentError(where + ": the camera must be finite with a positive scale");
    }
    if (view.silhouette != nullptr && !view.silhouette->Validate()) return InvalidArgumentError(where + ": the silhouette field's sizes disagree");
    for (size_t k = 0; k < view.targets.size(); ++k) {
      const ImageTarget& t = view.targets[k];
      GEOMOCAP_RETURN_IF_ERROR(check_joint(t.joint, t.end_site, where + " target " + std::to_string(k)));
      if (!t.pixel.allFinite() || !t.local_point.allFinite() || !(t.weight > 0) || !std::isfinite(t.weight)) {
        return InvalidArgumentError(where + " target " + std::to_string(k) + ": pixel, local point and weight must be finite, the weight positive");
      }
    }
  }
  for (size_t k = 0; k < problem.targets.size(); ++k) {
    const Target& t = problem.targets[k];
    const std::string where = "body fit 3D target " + std::to_string(k);
    GEOMOCAP_RETURN_IF_ERROR(check_joint(t.joint, t.end_site, where));
    if (!t.position.allFinite() || !t.local_point.allFinite() || !(t.weight > 0) || !std::isfinite(t.weight) || !t.axis_weights.allFinite() ||
        (t.axis_weights.array() < 0).any()) {
      return InvalidArgumentError(where + ": position, local point, weights must be finite, the weight positive");
    }
  }
  if (problem.facing && (!problem.facing->allFinite() || !(problem.facing_weight >= 0))) {
    return InvalidArgumentError("body fit: the facing direction and its weight must be finite");
  }

  // The warm start: the pose's rotations as Euler angles near the last solve's, within limits.
  Impl::State& x = m.x;
  x.t = pose->root_translation;
  x.r = pose->local_rotations[0].normalized().toRotationMatrix();
  for (int j = 1; j < n; ++j) {
    const size_t jj = static_cast<size_t>(j);
    const rig::Joint& joint = s.joints[jj];
    Eigen::Vector3d e = rig::QuaternionToEuler(pose->local_rotations[jj], joint.rotation_order, m.started ? m.x.angles[jj] : Eigen::Vector3d::Zero());
    for (int a = 0; a < 3; ++a) {
      const int q = m.param[jj][static_cast<size_t>(a)];
      if (q < 0) {
        e[a] = m.limits[jj].min_deg[a] * kPi / 180;
        continue;
      }
      const double lo = m.lo[static_cast<size_t>(q)], hi = m.hi[static_cast<size_t>(q)];
      // A hinge at the end of its range is a straight limb, where bending does not move the tip
      // to first order: start a little inside.
      const double inside = 0.01 * (hi - lo);
      e[a] = std::clamp(e[a], lo + inside, hi - inside);
    }
    x.angles[jj] = e;
  }
  if (m.started) {
    // The smoothness prior pulls toward the warm start itself.
    m.previous.t = x.t;
    m.previous.r = x.r;
    m.previous.angles = x.angles;
  }

  int it = 0;
  summary->initial_cost = -1;
  m.stopped = false;
  if (!m.started) {
    // A cold start: the labels alone first, quadratic, to get the limbs near their points;
    // then everything, the losses narrowing from wide.
    m.silhouettes = false;
    it += m.Minimise(problem, &x, std::max(1, m.options.first_frame_iterations / 2), 1e3, false, &summary->initial_cost);
    m.silhouettes = true;
    m.inside = false;
    it += m.Minimise(problem, &x, m.options.first_frame_iterations, m.options.cold_loss_widening, true, nullptr);
    m.inside = true;
    it += m.Minimise(problem, &x, m.options.first_frame_iterations / 2, 1, true, nullptr);
  } else {
    it += m.Minimise(problem, &x, m.options.max_iterations, m.options.warm_loss_widening, true, &summary->initial_cost);
  }
  if (m.stopped) {
    m.rejected = 0;
    return CancelledError("body fit: interrupted");
  }
  Impl::Stats stats;
  m.loss_scale = 1;
  summary->final_cost = m.Evaluate(problem, x, false, &stats);
  summary->iterations = it;
  summary->rejected = m.rejected;
  m.rejected = 0;
  summary->label_rms = stats.labels > 0 ? std::sqrt(stats.label_sq / static_cast<double>(stats.labels)) : 0;
  summary->target_rms = stats.targets > 0 ? std::sqrt(stats.target_sq / static_cast<double>(stats.targets)) : 0;

  pose->root_translation = x.t;
  pose->local_rotations[0] = Eigen::Quaterniond(x.r).normalized();
  for (int j = 1; j < n; ++j) {
    const size_t jj = static_cast<size_t>(j);
    pose->local_rotations[jj] = rig::EulerToQuaternion(x.angles[jj], s.joints[jj].rotation_order).normalized();
  }
  if (!pose->local_translations.empty()) pose->local_translations[0] = x.t;
  m.started = true;
  return Status::Ok();
}

}  // namespace geomocap::ik
