#include "geomocap/ik/body_model.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/pose.h"

namespace geomocap::ik {
namespace {

using R = rig::BoneRole;

// A point of the rest pose as a weighted sum of role positions.
using Blend = std::initializer_list<std::pair<R, double>>;

struct Spec {
  R attach;
  Blend start, end;
  double radius_start, radius_end;  // fractions of the height
  bool tip = false;                 // the end sphere touches `end` (an extremity's tip)
};

// Closest point of segment a-b to q: the parameter t in [0, 1].
double SegmentParameter(const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  return l2 > 1e-12 ? std::clamp((q - a).dot(d) / l2, 0.0, 1.0) : 0.0;
}

}  // namespace

StatusOr<BodyModel> MakeBodyModel(const rig::Skeleton& skeleton, const rig::ResolvedBoneMap& roles, double height, double radius_scale) {
  if (!(height > 0) || !std::isfinite(height)) return InvalidArgumentError("body model: the height must be positive");
  if (!(radius_scale > 0) || !std::isfinite(radius_scale)) return InvalidArgumentError("body model: radius_scale must be positive");
  for (int r = 0; r < rig::kNumBoneRoles; ++r) {
    const rig::ResolvedBonePoint& p = roles[static_cast<size_t>(r)];
    if (p.joint < 0 || p.joint >= skeleton.num_joints()) {
      return InvalidArgumentError(std::string("body model: role '") + rig::BoneRoleName(static_cast<R>(r)) + "' is not resolved on the skeleton");
    }
    if (p.end_site && !skeleton.joints[static_cast<size_t>(p.joint)].end_site) {
      return InvalidArgumentError(std::string("body model: role '") + rig::BoneRoleName(static_cast<R>(r)) + "' asks for a missing End Site");
    }
  }
  std::vector<Eigen::Isometry3d> rest(skeleton.joints.size());
  if (!rig::ComputeWorldTransforms(skeleton, rig::RestPose(skeleton), rest)) return InvalidArgumentError("body model: the skeleton's rest pose");
  auto at = [&](R role) {
    const rig::ResolvedBonePoint& p = roles[static_cast<size_t>(role)];
    const Eigen::Isometry3d& w = rest[static_cast<size_t>(p.joint)];
    return p.end_site ? Eigen::Vector3d(w * *skeleton.joints[static_cast<size_t>(p.joint)].end_site) : Eigen::Vector3d(w.translation());
  };
  auto blend = [&](Blend b) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (const auto& [role, w] : b) p += w * at(role);
    return p;
  };
  const std::initializer_list<Spec> specs = {
      {R::kNeck, {{R::kNeck, 1}}, {{R::kHead, 1}}, 0.028, 0.028},
      {R::kChest, {{R::kChest, 1}}, {{R::kLeftShoulder, 0.25}, {R::kRightShoulder, 0.25}, {R::kNeck, 0.5}}, 0.065, 0.065},
      {R::kChest, {{R::kLeftShoulder, 0.75}, {R::kChest, 0.25}}, {{R::kRightShoulder, 0.75}, {R::kChest, 0.25}}, 0.055, 0.055},
      {R::kSpine, {{R::kSpine, 1}}, {{R::kChest, 1}}, 0.072, 0.072},
      {R::kHips, {{R::kLeftHip, 0.5}, {R::kRightHip, 0.5}}, {{R::kSpine, 1}}, 0.072, 0.072},
      {R::kHips, {{R::kLeftHip, 1}}, {{R::kRightHip, 1}}, 0.06, 0.06},
      {R::kLeftShoulder, {{R::kLeftShoulder, 1}}, {{R::kLeftElbow, 1}}, 0.032, 0.028},
      {R::kLeftElbow, {{R::kLeftElbow, 1}}, {{R::kLeftWrist, 1}}, 0.027, 0.022},
      {R::kLeftWrist, {{R::kLeftWrist, 1}}, {{R::kLeftHandTip, 1}}, 0.022, 0.02, true},
      {R::kRightShoulder, {{R::kRightShoulder, 1}}, {{R::kRightElbow, 1}}, 0.032, 0.028},
      {R::kRightElbow, {{R::kRightElbow, 1}}, {{R::kRightWrist, 1}}, 0.027, 0.022},
      {R::kRightWrist, {{R::kRightWrist, 1}}, {{R::kRightHandTip, 1}}, 0.022, 0.02, true},
      {R::kLeftHip, {{R::kLeftHip, 1}}, {{R::kLeftKnee, 1}}, 0.055, 0.042},
      {R::kLeftKnee, {{R::kLeftKnee, 1}}, {{R::kLeftAnkle, 1}}, 0.04, 0.028},
      {R::kLeftAnkle, {{R::kLeftAnkle, 1}}, {{R::kLeftToe, 1}}, 0.03, 0.025, true},
      {R::kRightHip, {{R::kRightHip, 1}}, {{R::kRightKnee, 1}}, 0.055, 0.042},
      {R::kRightKnee, {{R::kRightKnee, 1}}, {{R::kRightAnkle, 1}}, 0.04, 0.028},
      {R::kRightAnkle, {{R::kRightAnkle, 1}}, {{R::kRightToe, 1}}, 0.03, 0.025, true},
  };
  BodyModel body;
  body.height = height;
  const double k = height * radius_scale;
  auto add = [&](R attach, Eigen::Vector3d start, Eigen::Vector3d end, double ra, double rb) {
    const int j = roles[static_cast<size_t>(attach)].joint;
    const Eigen::Isometry3d inv = rest[static_cast<size_t>(j)].inverse();
    body.capsules.push_back({j, inv * start, inv * end, ra, rb});
  };
  // The head: a sphere touching the head top, on a short axis toward the neck.
  {
    const Eigen::Vector3d top = at(R::kHeadTop), base = at(R::kHead);
    const Eigen::Vector3d up = top - base;
    const Eigen::Vector3d dir = up.norm() > 1e-9 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d::UnitY();
    const double r = 0.062 * k;
    const Eigen::Vector3d centre = top - r * dir;
    add(R::kHead, centre - 0.3 * r * dir, centre, r, r);
  }
  for (const Spec& s : specs) {
    const Eigen::Vector3d a = blend(s.start);
    Eigen::Vector3d b = blend(s.end);
    const double ra = s.radius_start * k, rb = s.radius_end * k;
    if (s.tip) {
      const Eigen::Vector3d d = b - a;
      const double len = d.norm();
      b = len > rb ? Eigen::Vector3d(b - d * (rb / len)) : a;
    }
    add(s.attach, a, b, ra, rb);
  }
  return body;
}

bool SilhouetteField::Validate() const {
  return cols >= 2 && rows >= 2 && cell_px > 0 && std::isfinite(cell_px) &&
         signed_distance.size() == static_cast<size_t>(cols) * static_cast<size_t>(rows) && origin.allFinite();
}

double SilhouetteField::SignedDistance(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  const double u = (p.x() - origin.x()) / cell_px, v = (p.y() - origin.y()) / cell_px;
  const double uc = std::clamp(u, 0.0, static_cast<double>(cols - 1)), vc = std::clamp(v, 0.0, static_cast<double>(rows - 1));
  const int i = std::min(static_cast<int>(uc), cols - 2), j = std::min(static_cast<int>(vc), rows - 2);
  const double fu = uc - i, fv = vc - j;
  const float* row0 = signed_distance.data() + static_cast<size_t>(j) * static_cast<size_t>(cols) + static_cast<size_t>(i);
  const float* row1 = row0 + cols;
  const double s00 = row0[0], s10 = row0[1], s01 = row1[0], s11 = row1[1];
  double value = (1 - fv) * ((1 - fu) * s00 + fu * s10) + fv * ((1 - fu) * s01 + fu * s11);
  Eigen::Vector2d g((1 - fv) * (s10 - s00) + fv * (s11 - s01), (1 - fu) * (s01 - s00) + fu * (s11 - s10));
  g /= cell_px;
  const Eigen::Vector2d beyond((u - uc) * cell_px, (v - vc) * cell_px);
  const double out = beyond.norm();
  if (out > 0) {
    // Past the grid: keep falling off as the distance to the grid grows.
    value -= out;
    const Eigen::Vector2d dir = beyond / out;
    g = g - g.dot(dir) * dir - dir;
  }
  if (gradient) *gradient = g;
  return value;
}

void ProjectBody(const BodyModel& body, const JointFrames& frames, const AffineCamera& camera, std::vector<ProjectedCapsule>* out) {
  out->resize(body.capsules.size());
  const double s = camera.PixelsPerUnit();
  for (size_t c = 0; c < body.capsules.size(); ++c) {
    const Capsule& k = body.capsules[c];
    const size_t j = static_cast<size_t>(k.joint);
    ProjectedCapsule& p = (*out)[c];
    p.a = camera.Project(frames.position[j] + frames.rotation[j] * k.start);
    p.b = camera.Project(frames.position[j] + frames.rotation[j] * k.end);
    p.radius_a = s * k.radius_start;
    p.radius_b = s * k.radius_end;
  }
}

double SilhouetteIoU(std::span<const ProjectedCapsule> body, const SilhouetteField& field, std::vector<uint8_t>* scratch) {
  if (!field.Validate()) return 0;
  // The body's cells: its bounding box in cell coordinates, which may pass the grid's.
  auto cell = [&](const Eigen::Vector2d& p) { return Eigen::Vector2d((p - field.origin) / field.cell_px); };
  double lo_u = 1e30, lo_v = 1e30, hi_u = -1e30, hi_v = -1e30;
  for (const ProjectedCapsule& c : body) {
    const double r = std::max(c.radius_a, c.radius_b) / field.cell_px;
    for (const Eigen::Vector2d& e : {cell(c.a), cell(c.b)}) {
      lo_u = std::min(lo_u, e.x() - r), hi_u = std::max(hi_u, e.x() + r);
      lo_v = std::min(lo_v, e.y() - r), hi_v = std::max(hi_v, e.y() + r);
    }
  }
  long inside = 0;
  for (float d : field.signed_distance) inside += d > 0 ? 1 : 0;
  if (body.empty() || !(hi_u >= lo_u)) return 0;
  // A body thrown far off (a bad fit) is clipped to a few grids' size: it is then all union.
  const double span = 4.0 * std::max(field.cols, field.rows);
  lo_u = std::max(lo_u, -span), lo_v = std::max(lo_v, -span), hi_u = std::min(hi_u, span), hi_v = std::min(hi_v, span);
  const int u0 = static_cast<int>(std::floor(lo_u)), v0 = static_cast<int>(std::floor(lo_v));
  const int w = static_cast<int>(std::ceil(hi_u)) - u0 + 1, h = static_cast<int>(std::ceil(hi_v)) - v0 + 1;
  if (w <= 0 || h <= 0) return 0;
  scratch->assign(static_cast<size_t>(w) * static_cast<size_t>(h), 0);
  for (const ProjectedCapsule& c : body) {
    const Eigen::Vector2d a = cell(c.a), b = cell(c.b);
    const double ra = c.radius_a / field.cell_px, rb = c.radius_b / field.cell_px, r = std::max(ra, rb);
    const int cu0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - r)) - u0);
    const int cu1 = std::min(w - 1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + r)) - u0);
    const int cv0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - r)) - v0);
    const int cv1 = std::min(h - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + r)) - v0);
    for (int y = cv0; y <= cv1; ++y) {
      uint8_t* row = scratch->data() + static_cast<size_t>(y) * static_cast<size_t>(w);
      for (int x = cu0; x <= cu1; ++x) {
        if (row[x]) continue;
        const Eigen::Vector2d q(x + u0, y + v0);
        const double t = SegmentParameter(q, a, b);
        const double rad = ra + t * (rb - ra);
        if ((q - (a + t * (b - a))).squaredNorm() <= rad * rad) row[x] = 1;
      }
    }
  }
  long both = 0, covered = 0;
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = scratch->data() + static_cast<size_t>(y) * static_cast<size_t>(w);
    const int gy = y + v0;
    for (int x = 0; x < w; ++x) {
      if (!row[x]) continue;
      ++covered;
      const int gx = x + u0;
      if (gx >= 0 && gy >= 0 && gx < field.cols && gy < field.rows && field.Inside(gx, gy)) ++both;
    }
  }
  const long all = covered + inside - both;
  return all > 0 ? static_cast<double>(both) / static_cast<double>(all) : 0;
}

}  // namespace geomocap::ik
