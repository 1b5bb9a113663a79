#include "geomocap/ik/body_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace geomocap::ik {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr size_t kMaxChain = 64;  // parameters a point can depend on (root 6 + 3 per ancestor)

// Cauchy's loss of a squared residual norm `r2` at scale `s`, and its reweighting factor.
double Cauchy(double r2, double s2) { return s2 * std::log1p(r2 / s2); }
double CauchyWeight(double r2, double s2) { return 1.0 / (1.0 + r2 / s2); }

// Post-multiplies `r` by the rotation of `angle` about its own axis `axis` (0 x, 1 y, 2 z).
void RotateAbout(Eigen::Matrix3d* r, int axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;  // R * R_axis changes columns i and j
  const Eigen::Vector3d ci = r->col(i), cj = r->col(j);
  r->col(i) = c * ci + s * cj;
  r->col(j) = -s * ci + c * cj;
}

Eigen::Matrix3d ExpMap(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Vector3d LogMap(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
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

struct BodyFitter::Impl {
  rig::Skeleton skeleton;
  std::vector<rig::JointLimits> limits;
  BodyModel body;
  Options options;

  // Parameters: 0-2 root translation, 3-5 a rotation of the root about the world axes (an
  // increment: the root's orientation is kept as a matrix), then the free Euler axes of the
  // joints in joint order.
  int num_params = 6;
  std::vector<std::array<int, 3>> param;  // per joint, by axis: parameter index, -1 when locked
  std::vector<double> lo, hi;             // per parameter (the root's: unbounded)
  std::vector<double> rest_w;             // per parameter: rest_weight x stiffness
  std::vector<std::vector<int>> chain;    // per joint: its ancestors below the root and itself, root side first

  struct State {
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    std::vector<Eigen::Vector3d> angles;  // per joint, by axis
  };
  State x, trial, previous;
  bool started = false;

  // Forward kinematics of the state last evaluated.
  JointFrames frames;
  std::vector<std::array<Eigen::Vector3d, 3>> axes;  // per joint, by axis: world axis of that angle
  std::vector<ProjectedCapsule> projected;

  // Graduated non-convexity: the robust losses' scales times this, from a wide start down to 1
  // over the first iterations, so that far residuals of a cold start still pull.
  double loss_scale = 1;
  int rejected = 0;
  bool silhouettes = true;  // false: the silhouette terms are left out (a cold start's first stage)
  bool inside = true;       // false: the inside term is left out (its second stage)
  Eigen::MatrixXd h, system;
  Eigen::VectorXd g, delta, rhs;
  std::vector<char> fixed;

  struct Stats {
    double label_sq = 0, target_sq = 0;
    long labels = 0, targets = 0;
  };

  void Fk(const State& s) {
    const int n = skeleton.num_joints();
    for (int j = 0; j < n; ++j) {
      const rig::Joint& joint = skeleton.joints[static_cast<size_t>(j)];
      const size_t jj = static_cast<size_t>(j);
      if (joint.parent < 0) {
        frames.position[jj] = s.t;
        frames.rotation[jj] = s.r;
        continue;
      }
      const size_t p = static_cast<size_t>(joint.parent);
      frames.position[jj] = frames.position[p] + frames.rotation[p] * joint.rest_offset;
      Eigen::Matrix3d r = frames.rotation[p];
      for (const int a : rig::RotationAxes(joint.rotation_order)) {
        axes[jj][static_cast<size_t>(a)] = r.col(a);
        RotateAbout(&r, a, s.angles[jj][a]);
      }
      frames.rotation[jj] = r;
    }
  }

  // The Jacobian of a point `p` rigid in joint `j`'s frame: per parameter it depends on, d p / d
  // parameter.
  struct PointJacobian {
    int n = 0;
    int index[kMaxChain];
    Eigen::Vector3d column[kMaxChain];
  };
  void Jacobian(int j, const Eigen::Vector3d& p, PointJacobian* out) const {
    int n = 0;
    for (int k = 0; k < 3; ++k) out->index[n] = k, out->column[n++] = Eigen::Vector3d::Unit(k);
    const Eigen::Vector3d lever = p - frames.position[0];
    for (int k = 0; k < 3; ++k) out->index[n] = 3 + k, out->column[n++] = Eigen::Vector3d::Unit(k).cross(lever);
    for (const int i : chain[static_cast<size_t>(j)]) {
      const size_t ii = static_cast<size_t>(i);
      const Eigen::Vector3d l = p - frames.position[ii];
      for (int a = 0; a < 3; ++a) {
        const int q = param[ii][static_cast<size_t>(a)];
        if (q < 0) continue;
        out->index[n] = q, out->column[n++] = axes[ii][static_cast<size_t>(a)].cross(l);
      }
    }
    out->n = n;
  }

  // Adds rows r = G p-residual with weight w: H += w J^T J, g += w J^T r (J = G dp/dq).
  template <int M>
  void Accumulate(const PointJacobian& jac, const Eigen::Matrix<double, M, 3>& gmat, const Eigen::Matrix<double, M, 1>& r, double w) {
    double v[static_cast<size_t>(M)][kMaxChain];
    for (int c = 0; c < jac.n; ++c) {
      const Eigen::Matrix<double, M, 1> col = gmat * jac.column[static_cast<size_t>(c)];
      for (int m = 0; m < M; ++m) v[m][c] = col[m];
    }
    for (int a = 0; a < jac.n; ++a) {
      const int ia = jac.index[a];
      double ga = 0;
      for (int m = 0; m < M; ++m) ga += v[m][a] * r[m];
      g[ia] += w * ga;
      for (int b = a; b < jac.n; ++b) {
        double s = 0;
        for (int m = 0; m < M; ++m) s += v[m][a] * v[m][b];
        const int ib = jac.index[b];
        if (ia <= ib) {
          h(ia, ib) += w * s;
        } else {
          h(ib, ia) += w * s;
        }
      }
    }
  }

  Eigen::Vector3d TargetPoint(int joint, bool end_site, const Eigen::Vector3d& local) const {
    Eigen::Vector3d l = local;
    if (end_site) l += *skeleton.joints[static_cast<size_t>(joint)].end_site;
    return frames.position[static_cast<size_t>(joint)] + frames.rotation[static_cast<size_t>(joint)] * l;
  }

  // The cost at `s`; with `build`, the normal equations at `s` too. `stats`: the unweighted
  // label and target residuals.
  double Evaluate(const FitProblem& problem, const State& s, bool build, Stats* stats) {
    Fk(s);
    if (build) {
      h.setZero();
      g.setZero();
    }
    double cost = 0;
    PointJacobian jac, jac_b;
    const double height = body.height;
    const double label_s2 = std::pow(options.label_scale * height * loss_scale, 2);
    const double sil_s2 = std::pow(options.silhouette_scale * height * loss_scale, 2);
    for (const ViewEvidence& view : problem.views) {
      const double scale = view.camera.PixelsPerUnit();
      if (!(scale > 0)) continue;
      const Eigen::Matrix<double, 2, 3> ga = view.camera.a / scale;
      // Labels.
      for (const ImageTarget& t : view.targets) {
        const Eigen::Vector3d p = TargetPoint(t.joint, t.end_site, t.local_point);
        const Eigen::Vector2d r = (view.camera.Project(p) - t.pixel) / scale;
        const double r2 = r.squaredNorm();
        const double w = options.label_weight * t.weight;
        cost += w * Cauchy(r2, label_s2);
        if (stats) stats->label_sq += r2, ++stats->labels;
        if (build) {
          Jacobian(t.joint, p, &jac);
          Accumulate<2>(jac, ga, r, w * CauchyWeight(r2, label_s2));
        }
      }
      const SilhouetteField* field = view.silhouette;
      if (field == nullptr || body.capsules.empty() || !silhouettes) continue;
      // Inside: points on each capsule's axis at least inside_depth of its radius in.
      const int ns = options.samples_per_capsule;
      const double w_in = options.inside_weight / ns;
      for (const Capsule& c : body.capsules) {
        if (!inside) break;
        const size_t j = static_cast<size_t>(c.joint);
        for (int i = 0; i < ns; ++i) {
          const double f = (i + 0.5) / ns;
          const Eigen::Vector3d local = c.start + f * (c.end - c.start);
          const Eigen::Vector3d p = frames.position[j] + frames.rotation[j] * local;
          const Eigen::Vector2d px = view.camera.Project(p);
          Eigen::Vector2d grad;
          const double sd = field->SignedDistance(px, &grad);
          const double want = options.inside_depth * (c.radius_start + f * (c.radius_end - c.radius_start)) * scale;
          if (sd >= want) continue;
          const double r = (want - sd) / scale;
          cost += w_in * Cauchy(r * r, sil_s2);
          if (build) {
            Jacobian(c.joint, p, &jac);
            const Eigen::Matrix<double, 1, 3> gm = -(grad.transpose() * view.camera.a) / scale;
            Accumulate<1>(jac, gm, Eigen::Matrix<double, 1, 1>(r), w_in * CauchyWeight(r * r, sil_s2));
          }
        }
      }
      // Coverage: every sample of the silhouette within some capsule.
      if (field->samples.empty()) continue;
      ProjectBody(body, frames, view.camera, &projected);
      const double w_cov = options.cover_weight * static_cast<double>(body.capsules.size()) / static_cast<double>(field->samples.size());
      for (const Eigen::Vector2d& q : field->samples) {
        double best = std::numeric_limits<double>::infinity(), best_t = 0;
        int best_c = -1;
        for (size_t c = 0; c < projected.size(); ++c) {
          const ProjectedCapsule& k = projected[c];
          const Eigen::Vector2d d = k.b - k.a;
          const double l2 = d.squaredNorm();
          const double t = l2 > 1e-12 ? std::clamp((q - k.a).dot(d) / l2, 0.0, 1.0) : 0.0;
          const double dist = (q - (k.a + t * d)).norm() - (k.radius_a + t * (k.radius_b - k.radius_a));
          if (dist < best) best = dist, best_t = t, best_c = static_cast<int>(c);
        }
        if (!(best > 0)) continue;
        const double r = best / scale;
        cost += w_cov * Cauchy(r * r, sil_s2);
        if (build) {
          // d = |q - c| - r(t), c = a + t (b - a), t the closest point's parameter (moving with
          // a and b when inside (0, 1): the radius tapers along it).
          const Capsule& c = body.capsules[static_cast<size_t>(best_c)];
          const ProjectedCapsule& k = projected[static_cast<size_t>(best_c)];
          const size_t j = static_cast<size_t>(c.joint);
          const Eigen::Vector2d e = k.b - k.a;
          const Eigen::Vector2d to = q - (k.a + best_t * e);
          const double len = to.norm();
          if (len < 1e-9) continue;
          const Eigen::Vector2d u = to / len;
          Eigen::Vector2d da = -(1 - best_t) * u, db = -best_t * u;
          const double l2 = e.squaredNorm();
          if (best_t > 0 && best_t < 1 && l2 > 1e-12) {
            const double dr = k.radius_b - k.radius_a;
            da -= dr * (-(e + (q - k.a)) + 2 * best_t * e) / l2;
            db -= dr * ((q - k.a) - 2 * best_t * e) / l2;
          }
          const Eigen::Vector3d pa = frames.position[j] + frames.rotation[j] * c.start;
          const Eigen::Vector3d pb = frames.position[j] + frames.rotation[j] * c.end;
          Jacobian(c.joint, pa, &jac);
          Jacobian(c.joint, pb, &jac_b);
          const Eigen::Matrix<double, 1, 3> ga_row = da.transpose() * view.camera.a / scale;
          const Eigen::Matrix<double, 1, 3> gb_row = db.transpose() * view.camera.a / scale;
          for (int col = 0; col < jac.n; ++col) jac.column[col] = Eigen::Vector3d::Constant((ga_row * jac.column[col] + gb_row * jac_b.column[col]).value());
          Accumulate<1>(jac, Eigen::Matrix<double, 1, 3>(1.0 / 3, 1.0 / 3, 1.0 / 3), Eigen::Matrix<double, 1, 1>(r), w_cov * CauchyWeight(r * r, sil_s2));
        }
      }
    }
    // 3D targets.
    for (const Target& t : problem.targets) {
      const Eigen::Vector3d p = TargetPoint(t.joint, t.end_site, t.local_point);
      const Eigen::Vector3d sw = t.axis_weights.cwiseSqrt();
      const Eigen::Vector3d r = sw.cwiseProduct(p - t.position);
      cost += t.weight * r.squaredNorm();
      if (stats) stats->target_sq += (p - t.position).cwiseProduct(t.axis_weights.cwiseMin(1.0).cwiseSign()).squaredNorm(), ++stats->targets;
      if (build) {
        Jacobian(t.joint, p, &jac);
        Accumulate<3>(jac, Eigen::Matrix3d(sw.asDiagonal()), r, t.weight);
      }
    }
    // Heading: the pelvis's forward, flattened, toward the wish.
    if (problem.facing && problem.facing_weight > 0) {
      Eigen::Vector3d want(problem.facing->x(), 0, problem.facing->z());
      if (want.norm() > 1e-9) {
        want.normalize();
        const Eigen::Vector3d f = s.r.col(2);
        const Eigen::Vector2d r(f.x() - want.x(), f.z() - want.z());
        cost += problem.facing_weight * r.squaredNorm();
        if (build) {
          for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d d = Eigen::Vector3d::Unit(k).cross(f);
            g[3 + k] += problem.facing_weight * (d.x() * r.x() + d.z() * r.y());
            for (int l = k; l < 3; ++l) {
              const Eigen::Vector3d e = Eigen::Vector3d::Unit(l).cross(f);
              h(3 + k, 3 + l) += problem.facing_weight * (d.x() * e.x() + d.z() * e.z());
            }
          }
        }
      }
    }
    // Priors.
    const bool smooth = started;
    const double ws = smooth ? options.smooth_weight : 0.0, wr = smooth ? options.root_smooth_weight : 0.0;
    if (wr > 0) {
      const Eigen::Vector3d dt = s.t - previous.t;
      const Eigen::Vector3d dr = LogMap(s.r * previous.r.transpose());
      cost += wr * (dt.squaredNorm() + dr.squaredNorm());
      if (build) {
        for (int k = 0; k < 3; ++k) {
          h(k, k) += wr, g[k] += wr * dt[k];
          h(3 + k, 3 + k) += wr, g[3 + k] += wr * dr[k];
        }
      }
    }
    for (size_t j = 1; j < param.size(); ++j) {
      for (int a = 0; a < 3; ++a) {
        const int q = param[j][static_cast<size_t>(a)];
        if (q < 0) continue;
        const double v = s.angles[j][a], dv = v - previous.angles[j][a];
        const double wq = rest_w[static_cast<size_t>(q)];
        cost += ws * dv * dv + wq * v * v;
        if (build) h(q, q) += ws + wq, g[q] += ws * dv + wq * v;
      }
    }
    if (build) h.triangularView<Eigen::StrictlyLower>() = h.transpose();
    return cost;
  }

  // Levenberg-Marquardt from `at` for at most `iterations` steps; the robust losses start
  // `widen` times wider (halving to 1 each iteration when `narrow`, else held). Returns the
  // iterations taken; `initial` (when given) the starting cost.
  int Minimise(const FitProblem& problem, State* at, int iterations, double widen, bool narrow, double* initial) {
    const int n = skeleton.num_joints();
    loss_scale = std::max(1.0, widen);
    double cost = Evaluate(problem, *at, true, nullptr);
    if (initial) *initial = cost;
    double lambda = 1e-3;
    int it = 0;
    for (; it < iterations; ++it) {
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

  void Step(const State& from, const Eigen::VectorXd& d, State* to) const {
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
};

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
