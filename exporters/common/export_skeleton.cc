#include "geomocap/exporters/export_skeleton.h"

#include <cmath>
#include <set>

namespace geomocap::exporters {
namespace {

// Tails closer than this to their joint (clip units: 1 mm in metres) give no direction, as in
// Blender's BVH importer, which then puts the tail a tenth of a unit up.
constexpr double kZeroLength = 1e-3;
constexpr double kUpTail = 0.1;
// End Sites shorter than this are no bone of their own (the zero End Site a BVH leaf JOINT
// closes with).
constexpr double kNoEndSite = 1e-9;

}  // namespace

Eigen::Quaterniond BlenderRollZeroFrame(const Eigen::Vector3d& direction) {
  const double norm = direction.norm();
  if (!(norm > 0)) return Eigen::Quaterniond::Identity();
  const Eigen::Vector3d n = direction / norm;
  const double x = n.x(), y = n.y(), z = n.z();
  // Blender's vec_roll_to_mat3_normalized with roll 0: the rotation taking +Y to n about the
  // axis +Y x n; next to -Y (where that axis is undefined) the half turn about Z, with the
  // same thresholds (theta = 1 + y, and x^2 + z^2 against 2.5e-4^2).
  constexpr double kSafe = 6.1e-3, kCritical = 2.5e-4;
  double theta = 1 + y;
  const double theta_alt = x * x + z * z;
  Eigen::Matrix3d m;
  if (theta > kSafe || theta_alt > kCritical * kCritical) {
    if (theta <= kSafe) theta = theta_alt * 0.5 + theta_alt * theta_alt * 0.125;
    m.col(0) << 1 - x * x / theta, -x, -x * z / theta;
    m.col(1) << x, y, z;
    m.col(2) << -x * z / theta, -z, 1 - z * z / theta;
  } else {
    m = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  }
  return Eigen::Quaterniond(m).normalized();
}

Eigen::Quaterniond ExportSkeleton::FileRotation(int j, const Eigen::Quaterniond& local) const {
  const ExportJoint& e = joints[static_cast<size_t>(j)];
  const Eigen::Quaterniond parent = e.parent < 0 ? Eigen::Quaterniond::Identity() : joints[static_cast<size_t>(e.parent)].frame;
  return (parent.conjugate() * local * e.frame).normalized();
}

Eigen::Vector3d ExportSkeleton::FileTranslation(int j, const Eigen::Vector3d& t) const {
  const ExportJoint& e = joints[static_cast<size_t>(j)];
  return e.parent < 0 ? t : joints[static_cast<size_t>(e.parent)].frame.conjugate() * t;
}

Eigen::Quaterniond ExportSkeleton::RestRotation(int j) const { return FileRotation(j, Eigen::Quaterniond::Identity()); }

ExportSkeleton MakeExportSkeleton(const rig::Skeleton& skeleton, BoneNames names, const rig::BoneMap* map, BoneAxes axes) {
  const size_t n = skeleton.joints.size();
  ExportSkeleton out;
  const std::vector<std::string> joint_names = ExportJointNames(skeleton, names, map, true);
  // End Sites a role names (a BVH's head top): the leaf takes the role's name.
  std::vector<const char*> end_role(n, nullptr);
  if (names == BoneNames::kRetarget && map != nullptr) {
    if (auto resolved = rig::ResolveBoneMap(*map, skeleton); resolved.ok()) {
      for (int r = 0; r < rig::kNumBoneRoles; ++r) {
        const rig::ResolvedBonePoint& p = (*resolved)[static_cast<size_t>(r)];
        if (p.joint >= 0 && p.end_site && end_role[static_cast<size_t>(p.joint)] == nullptr) {
          end_role[static_cast<size_t>(p.joint)] = RetargetBoneName(static_cast<rig::BoneRole>(r), true);
        }
      }
    }
  }
  std::set<std::string> used(joint_names.begin(), joint_names.end());
  for (size_t j = 0; j < n; ++j) {
    ExportJoint e;
    e.name = joint_names[j];
    e.parent = skeleton.joints[j].parent;
    e.joint = static_cast<int>(j);
    e.offset = skeleton.joints[j].rest_offset;
    out.joints.push_back(e);
  }
  for (size_t j = 0; j < n; ++j) {
    const std::optional<Eigen::Vector3d>& site = skeleton.joints[j].end_site;
    if (!site || site->norm() < kNoEndSite) continue;
    ExportJoint e;
    const std::string base = end_role[j] != nullptr ? std::string(end_role[j]) : joint_names[j] + "_End";
    e.name = base;
    for (int k = 2; used.count(e.name); ++k) e.name = base + "_" + std::to_string(k);
    used.insert(e.name);
    e.parent = static_cast<int>(j);
    e.offset = *site;
    out.joints.push_back(e);
  }
  const size_t total = out.joints.size();
  out.children.assign(total, {});
  for (size_t j = 0; j < total; ++j) {
    ExportJoint& e = out.joints[j];
    if (e.parent >= 0) {
      e.rest_world = out.joints[static_cast<size_t>(e.parent)].rest_world + e.offset;
      out.children[static_cast<size_t>(e.parent)].push_back(static_cast<int>(j));
    } else {
      e.rest_world = e.offset;
    }
  }
  for (size_t j = 0; j < total; ++j) {
    const std::vector<int>& c = out.children[j];
    Eigen::Vector3d tail = Eigen::Vector3d::Zero();
    for (int k : c) tail += out.joints[static_cast<size_t>(k)].offset;
    if (!c.empty()) tail /= static_cast<double>(c.size());
    out.joints[j].tail = tail.norm() > kZeroLength ? tail : Eigen::Vector3d(0, kUpTail, 0);
    if (axes == BoneAxes::kBlender) out.joints[j].frame = BlenderRollZeroFrame(out.joints[j].tail);
  }
  return out;
}

}  // namespace geomocap::exporters
