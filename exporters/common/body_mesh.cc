#include "geomocap/exporters/body_mesh.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "geomocap/rig/pose.h"

namespace geomocap::exporters {
namespace {

using R = rig::BoneRole;

struct Bone {
  int joint;  // drives it
  int child;  // the joint at b; -1 for an End Site
  Eigen::Vector3d a, b;
  double radius;
  Eigen::Vector3d draw_a, draw_b;  // the capsule's axis: a..b with its ends pulled in where it would bulge
};

bool IsTrunk(std::optional<R> r) { return r && (*r == R::kHips || *r == R::kSpine || *r == R::kChest); }

// Radius of the bone from joint `p` (role rp) to a child of role rc, fraction of the height.
std::optional<double> RoleRadius(std::optional<R> rp, std::optional<R> rc) {
  if (!rp) return std::nullopt;
  switch (*rp) {
    case R::kHips:
    case R::kSpine:
    case R::kChest: return IsTrunk(rc) || rc == R::kNeck ? 0.075 : 0.04;
    case R::kNeck: return 0.03;
    case R::kHead: return 0.06;
    case R::kLeftShoulder:
    case R::kRightShoulder: return 0.028;
    case R::kLeftElbow:
    case R::kRightElbow: return 0.023;
    case R::kLeftWrist:
    case R::kRightWrist: return 0.02;
    case R::kLeftHip:
    case R::kRightHip: return 0.045;
    case R::kLeftKnee:
    case R::kRightKnee: return 0.033;
    case R::kLeftAnkle:
    case R::kRightAnkle: return 0.013;  // the foot's underside: the toe tip is ~1 % of the height off the floor
    default: return std::nullopt;
  }
}

double SegmentDistance(const Eigen::Vector3d& v, const Bone& bone) {
  const Eigen::Vector3d d = bone.b - bone.a;
  const double t = std::clamp((v - bone.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (v - (bone.a + t * d)).norm();
}

void AddCapsule(const Bone& bone, const BodyMeshOptions& o, BodyMesh* mesh) {
  const Eigen::Vector3d axis = (bone.b - bone.a).normalized();
  const Eigen::Vector3d& a = bone.draw_a;
  const Eigen::Vector3d& b = bone.draw_b;
  const Eigen::Vector3d e1 = axis.unitOrthogonal();
  const Eigen::Vector3d e2 = axis.cross(e1);
  const auto first = static_cast<std::uint32_t>(mesh->positions.size());
  auto vertex = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& normal) {
    mesh->positions.push_back((centre + bone.radius * normal).cast<float>());
    mesh->normals.push_back(normal.normalized().cast<float>());
  };
  // Latitudes from the pole at a (-90 degrees) to the pole at b (+90): the rings of the lower
  // cap around a, then the upper cap's around b, the cylinder between the two equators.
  vertex(a, -axis);
  std::vector<std::pair<double, const Eigen::Vector3d*>> rings;
  for (int k = 1; k <= o.rings; ++k) rings.emplace_back(-std::numbers::pi / 2 + k * (std::numbers::pi / 2) / o.rings, &a);
  for (int k = 0; k < o.rings; ++k) rings.emplace_back(k * (std::numbers::pi / 2) / o.rings, &b);
  for (const auto& [lat, centre] : rings) {
    for (int s = 0; s < o.sides; ++s) {
      const double lon = 2 * std::numbers::pi * s / o.sides;
      const Eigen::Vector3d n = std::cos(lat) * (std::cos(lon) * e1 + std::sin(lon) * e2) + std::sin(lat) * axis;
      vertex(*centre, n);
    }
  }
  vertex(b, axis);
  const auto sides = static_cast<std::uint32_t>(o.sides);
  const auto ring_count = static_cast<std::uint32_t>(rings.size());
  auto at = [&](std::uint32_t ring, std::uint32_t s) { return first + 1 + ring * sides + s % sides; };
  const std::uint32_t top = first + 1 + ring_count * sides;
  for (std::uint32_t s = 0; s < sides; ++s) {
    // Seen from outside, longitude runs counter-clockwise around +axis.
    mesh->indices.insert(mesh->indices.end(), {first, at(0, s + 1), at(0, s)});
    for (std::uint32_t r = 0; r + 1 < ring_count; ++r) {
      mesh->indices.insert(mesh->indices.end(), {at(r, s), at(r, s + 1), at(r + 1, s + 1)});
      mesh->indices.insert(mesh->indices.end(), {at(r, s), at(r + 1, s + 1), at(r + 1, s)});
    }
    mesh->indices.insert(mesh->indices.end(), {at(ring_count - 1, s), at(ring_count - 1, s + 1), top});
  }
}

}  // namespace

BodyMesh MakeCapsuleBody(const rig::Skeleton& skeleton, const rig::BoneMap* map, const BodyMeshOptions& options) {
  BodyMesh mesh;
  const size_t n = skeleton.joints.size();
  if (n == 0 || options.sides < 3 || options.rings < 1) return mesh;
  // Rest-pose world positions: identity rotations, so each joint is its parent plus its offset.
  std::vector<Eigen::Vector3d> world(n);
  for (size_t j = 0; j < n; ++j) {
    const rig::Joint& joint = skeleton.joints[j];
    world[j] = (joint.parent < 0 ? Eigen::Vector3d::Zero() : world[static_cast<size_t>(joint.parent)]) + joint.rest_offset;
  }
  Eigen::AlignedBox3d box;
  for (size_t j = 0; j < n; ++j) {
    box.extend(world[j]);
    if (skeleton.joints[j].end_site) box.extend(world[j] + *skeleton.joints[j].end_site);
  }
  const double height = std::max(box.sizes().y(), box.sizes().maxCoeff());
  if (!(height > 0)) return mesh;

  std::vector<std::optional<R>> role(n);
  if (map != nullptr) {
    if (auto resolved = rig::ResolveBoneMap(*map, skeleton); resolved.ok()) {
      for (int r = 0; r < rig::kNumBoneRoles; ++r) {
        const rig::ResolvedBonePoint& p = (*resolved)[static_cast<size_t>(r)];
        if (p.joint >= 0 && !p.end_site && !role[static_cast<size_t>(p.joint)]) role[static_cast<size_t>(p.joint)] = static_cast<R>(r);
      }
    }
  }
  std::vector<Bone> bones;
  auto add = [&](int j, int child, const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::optional<R> child_role) {
    const double length = (b - a).norm();
    if (length < 1e-6 * height) return;
    const std::optional<double> by_role = RoleRadius(role[static_cast<size_t>(j)], child_role);
    const double radius = by_role ? *by_role * height : std::clamp(0.2 * length, 0.012 * height, 0.04 * height);
    bones.push_back({j, child, a, b, radius, a, b});
  };
  for (size_t j = 1; j < n; ++j) {
    const int p = skeleton.joints[j].parent;
    add(p, static_cast<int>(j), world[static_cast<size_t>(p)], world[j], role[j]);
  }
  for (size_t j = 0; j < n; ++j) {
    if (skeleton.joints[j].end_site) add(static_cast<int>(j), -1, world[j], world[j] + *skeleton.joints[j].end_site, std::nullopt);
  }
  // A capsule's round end reaches a radius past its joint. Where the next bone is thinner (or
  // there is none: a head top, a hand or toe tip) the end is pulled in by the difference, so
  // the head ends at the head top, the feet at their tips and the chest below the neck; where
  // the next bone is as thick, the ends overlap and the joint stays round, not pinched.
  std::vector<double> thickest_from(n, 0.0), thickest_into(n, 0.0);
  for (const Bone& bone : bones) {
    thickest_from[static_cast<size_t>(bone.joint)] = std::max(thickest_from[static_cast<size_t>(bone.joint)], bone.radius);
    if (bone.child >= 0) thickest_into[static_cast<size_t>(bone.child)] = bone.radius;
  }
  for (Bone& bone : bones) {
    const double length = (bone.b - bone.a).norm();
    const Eigen::Vector3d axis = (bone.b - bone.a) / length;
    const double next = bone.child >= 0 ? thickest_from[static_cast<size_t>(bone.child)] : 0.0;
    const double in_a = std::max(0.0, bone.radius - thickest_into[static_cast<size_t>(bone.joint)]);
    const double in_b = std::max(0.0, bone.radius - next);
    // Never past each other: a bone shorter than its pulled-in ends becomes a ball.
    const double scale = in_a + in_b > length ? length / (in_a + in_b) : 1.0;
    bone.draw_a = bone.a + scale * in_a * axis;
    bone.draw_b = bone.b - scale * in_b * axis;
  }
  for (const Bone& bone : bones) AddCapsule(bone, options, &mesh);

  const size_t vertices = mesh.positions.size();
  mesh.joints.resize(vertices);
  mesh.weights.resize(vertices);
  std::vector<double> influence(n);
  for (size_t v = 0; v < vertices; ++v) {
    std::fill(influence.begin(), influence.end(), 0.0);
    const Eigen::Vector3d p = mesh.positions[v].cast<double>();
    for (const Bone& bone : bones) {
      const double d = std::max(SegmentDistance(p, bone) / bone.radius, 1e-3);
      influence[static_cast<size_t>(bone.joint)] = std::max(influence[static_cast<size_t>(bone.joint)], 1 / (d * d * d * d));
    }
    std::array<int, 4> best = {-1, -1, -1, -1};
    for (size_t j = 0; j < n; ++j) {
      for (int k = 0; k < 4; ++k) {
        if (best[static_cast<size_t>(k)] < 0 || influence[j] > influence[static_cast<size_t>(best[static_cast<size_t>(k)])]) {
          for (int m = 3; m > k; --m) best[static_cast<size_t>(m)] = best[static_cast<size_t>(m - 1)];
          best[static_cast<size_t>(k)] = static_cast<int>(j);
          break;
        }
      }
    }
    double total = 0;
    for (int b : best) total += b >= 0 ? influence[static_cast<size_t>(b)] : 0;
    std::array<double, 4> w{};
    double kept = 0;
    for (size_t k = 0; k < 4; ++k) {
      w[k] = best[k] >= 0 ? influence[static_cast<size_t>(best[k])] / total : 0;
      if (k > 0 && w[k] < options.min_weight) w[k] = 0;
      kept += w[k];
    }
    // In float, the shares must still sum to 1: the remainder goes to the largest (slot 0).
    float rest = 1.0f;
    for (size_t k = 1; k < 4; ++k) {
      mesh.joints[v][k] = w[k] > 0 ? static_cast<std::uint16_t>(best[k]) : 0;
      mesh.weights[v][k] = static_cast<float>(w[k] / kept);
      rest -= mesh.weights[v][k];
    }
    mesh.joints[v][0] = static_cast<std::uint16_t>(best[0]);
    mesh.weights[v][0] = rest;
  }
  if (vertices > 0) {
    mesh.min = mesh.max = mesh.positions.front();
    for (const Eigen::Vector3f& p : mesh.positions) {
      mesh.min = mesh.min.cwiseMin(p);
      mesh.max = mesh.max.cwiseMax(p);
    }
  }
  return mesh;
}

}  // namespace geomocap::exporters
