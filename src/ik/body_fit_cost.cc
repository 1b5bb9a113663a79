// The image fit's cost and its normal equations (ik/body_fit.h's objective), term by term.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "body_fit_impl.h"

namespace geomocap::ik {
namespace {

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

Eigen::Vector3d LogMap(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

}  // namespace

void BodyFitter::Impl::Fk(const State& s) {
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

void BodyFitter::Impl::Jacobian(int j, const Eigen::Vector3d& p, PointJacobian* out) const {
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

double BodyFitter::Impl::Evaluate(const FitProblem& problem, const State& s, bool build, Stats* stats) {
  Fk(s);
  if (build) {
    h.setZero();
    g.setZero();
  }
  double cost = 0;
  for (const ViewEvidence& view : problem.views) {
    if (!(view.camera.PixelsPerUnit() > 0)) continue;
    cost += LabelTerms(view, build, stats);
    if (view.silhouette == nullptr || body.capsules.empty() || !silhouettes) continue;
    if (inside) cost += InsideTerms(view, build);
    cost += CoverTerms(view, build);
  }
  cost += TargetTerms(problem, build, stats);
  cost += HeadingTerm(problem, s, build);
  cost += PriorTerms(s, build);
  if (build) h.triangularView<Eigen::StrictlyLower>() = h.transpose();
  return cost;
}

double BodyFitter::Impl::LabelTerms(const ViewEvidence& view, bool build, Stats* stats) {
  const double scale = view.camera.PixelsPerUnit();
  const Eigen::Matrix<double, 2, 3> ga = view.camera.a / scale;
  const double label_s2 = std::pow(options.label_scale * body.height * loss_scale, 2);
  double cost = 0;
  PointJacobian jac;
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
  return cost;
}

// Points on each capsule's axis at least inside_depth of its radius in.
double BodyFitter::Impl::InsideTerms(const ViewEvidence& view, bool build) {
  const SilhouetteField& field = *view.silhouette;
  const double scale = view.camera.PixelsPerUnit();
  const double sil_s2 = std::pow(options.silhouette_scale * body.height * loss_scale, 2);
  const int ns = options.samples_per_capsule;
  const double w_in = options.inside_weight / ns;
  double cost = 0;
  PointJacobian jac;
  for (const Capsule& c : body.capsules) {
    const size_t j = static_cast<size_t>(c.joint);
    for (int i = 0; i < ns; ++i) {
      const double f = (i + 0.5) / ns;
      const Eigen::Vector3d local = c.start + f * (c.end - c.start);
      const Eigen::Vector3d p = frames.position[j] + frames.rotation[j] * local;
      const Eigen::Vector2d px = view.camera.Project(p);
      Eigen::Vector2d grad;
      const double sd = field.SignedDistance(px, &grad);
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
  return cost;
}

// Every sample of the silhouette within some capsule.
double BodyFitter::Impl::CoverTerms(const ViewEvidence& view, bool build) {
  const SilhouetteField& field = *view.silhouette;
  if (field.samples.empty()) return 0;
  const double scale = view.camera.PixelsPerUnit();
  const double sil_s2 = std::pow(options.silhouette_scale * body.height * loss_scale, 2);
  ProjectBody(body, frames, view.camera, &projected);
  const double w_cov = options.cover_weight * static_cast<double>(body.capsules.size()) / static_cast<double>(field.samples.size());
  double cost = 0;
  PointJacobian jac, jac_b;
  for (const Eigen::Vector2d& q : field.samples) {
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
    if (!build) continue;
    // d = |q - c| - r(t), c = a + t (b - a), t the closest point's parameter (moving with a and
    // b when inside (0, 1): the radius tapers along it).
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
  return cost;
}

double BodyFitter::Impl::TargetTerms(const FitProblem& problem, bool build, Stats* stats) {
  double cost = 0;
  PointJacobian jac;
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
  return cost;
}

// The pelvis's forward, flattened, toward the wish.
double BodyFitter::Impl::HeadingTerm(const FitProblem& problem, const State& s, bool build) {
  if (!problem.facing || !(problem.facing_weight > 0)) return 0;
  Eigen::Vector3d want(problem.facing->x(), 0, problem.facing->z());
  if (!(want.norm() > 1e-9)) return 0;
  want.normalize();
  const Eigen::Vector3d f = s.r.col(2);
  const Eigen::Vector2d r(f.x() - want.x(), f.z() - want.z());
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
  return problem.facing_weight * r.squaredNorm();
}

// Smoothness toward the previous frame (after the first solve) and the rest pose's pull.
double BodyFitter::Impl::PriorTerms(const State& s, bool build) {
  double cost = 0;
  const double ws = started ? options.smooth_weight : 0.0, wr = started ? options.root_smooth_weight : 0.0;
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
  return cost;
}

}  // namespace geomocap::ik
