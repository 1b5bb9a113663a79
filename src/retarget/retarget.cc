#include "geomocap/retarget/retarget.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "geomocap/rig/kinematics.h"

namespace geomocap::retarget {
namespace {

using R = rig::BoneRole;

// A bone: the role whose joint turns, and the role its direction points to.
struct BoneSpec {
  R carrier;
  R next;
};
constexpr std::array<BoneSpec, 16> kBones = {{
    {R::kSpine, R::kChest}, {R::kChest, R::kNeck}, {R::kNeck, R::kHead}, {R::kHead, R::kHeadTop},
    {R::kLeftShoulder, R::kLeftElbow}, {R::kLeftElbow, R::kLeftWrist}, {R::kLeftWrist, R::kLeftHandTip},
    {R::kRightShoulder, R::kRightElbow}, {R::kRightElbow, R::kRightWrist}, {R::kRightWrist, R::kRightHandTip},
    {R::kLeftHip, R::kLeftKnee}, {R::kLeftKnee, R::kLeftAnkle}, {R::kLeftAnkle, R::kLeftToe},
    {R::kRightHip, R::kRightKnee}, {R::kRightKnee, R::kRightAnkle}, {R::kRightAnkle, R::kRightToe},
}};

const rig::ResolvedBonePoint& Role(const Character& c, R role) { return c.roles[static_cast<size_t>(role)]; }

std::vector<Eigen::Isometry3d> Fk(const rig::Skeleton& s, const rig::Pose& pose) {
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  rig::ComputeWorldTransforms(s, pose, world);
  return world;
}

// World -> canonical (rows: the subject's left, up, forward), from the rest pose.
StatusOr<Eigen::Matrix3d> CanonicalFrame(const Character& c, const std::vector<Eigen::Isometry3d>& rest) {
  const Eigen::Vector3d hips = RolePosition(c, rest, R::kHips);
  const Eigen::Vector3d up = RolePosition(c, rest, R::kHead) - hips;
  const Eigen::Vector3d across = (RolePosition(c, rest, R::kLeftHip) - RolePosition(c, rest, R::kRightHip)) +
                                 (RolePosition(c, rest, R::kLeftShoulder) - RolePosition(c, rest, R::kRightShoulder));
  if (up.norm() < 1e-9) return DataError("the rest pose has its hips and head at one point");
  const Eigen::Vector3d u = up.normalized();
  Eigen::Vector3d left = across - across.dot(u) * u;
  if (left.norm() < 1e-9) return DataError("the rest pose has its left and right hips and shoulders on one vertical");
  left.normalize();
  Eigen::Matrix3d k;
  k.row(0) = left.transpose();
  k.row(1) = u.transpose();
  k.row(2) = left.cross(u).transpose();
  // Files are drawn along their axes: a rest pose a few degrees off them (a lean, uneven
  // shoulders) is the skeleton's shape, which the bones' alignment takes care of, not a turn
  // of the whole world, which would swing a walk's far end by centimetres a degree. So the
  // frame snaps to the file's nearest axes when every axis is within 30 degrees of one.
  Eigen::Matrix3d snapped = Eigen::Matrix3d::Zero();
  for (int r = 0; r < 3; ++r) {
    Eigen::Index axis = 0;
    k.row(r).cwiseAbs().maxCoeff(&axis);
    snapped(r, axis) = k(r, axis) > 0 ? 1 : -1;
  }
  const bool axes = (snapped * snapped.transpose()).isIdentity(1e-12) && snapped.determinant() > 0;
  if (axes && (k.cwiseProduct(snapped)).rowwise().sum().minCoeff() > std::cos(30 * std::numbers::pi / 180)) return snapped;
  return k;
}

struct Prepared {
  std::vector<Eigen::Isometry3d> rest;  // world, rest pose
  Eigen::Matrix3d canonical;
  double hip_height = 0;  // the hips above the lowest foot point at rest: the legs' length
};

StatusOr<Prepared> Prepare(const Character& c) {
  Prepared p;
  p.rest = Fk(c.skeleton, c.rest);
  GEOMOCAP_ASSIGN_OR_RETURN(p.canonical, CanonicalFrame(c, p.rest));
  const Eigen::Vector3d hips = RolePosition(c, p.rest, R::kHips);
  double lowest = std::numeric_limits<double>::infinity();
  for (R r : {R::kLeftAnkle, R::kRightAnkle, R::kLeftToe, R::kRightToe}) lowest = std::min(lowest, (p.canonical * RolePosition(c, p.rest, r)).y());
  p.hip_height = (p.canonical * hips).y() - lowest;
  return p;
}

}  // namespace

StatusOr<Character> MakeCharacter(const rig::Skeleton& skeleton, const rig::Pose& rest, const rig::BoneMap& map) {
  GEOMOCAP_RETURN_IF_ERROR(skeleton.Validate());
  Character c;
  c.skeleton = skeleton;
  c.rest = rest;
  if (c.rest.local_rotations.empty()) c.rest = rig::RestPose(skeleton);
  c.rest.local_translations.clear();
  if (Status s = rig::ValidatePose(skeleton, c.rest); !s.ok()) return InvalidArgumentError("rest pose: " + s.message());
  GEOMOCAP_ASSIGN_OR_RETURN(c.roles, rig::ResolveBoneMap(map, skeleton));
  return c;
}

Eigen::Vector3d RolePosition(const Character& c, const std::vector<Eigen::Isometry3d>& world, R role) {
  return rig::RolePosition(c.skeleton, world, Role(c, role));
}

double StandingHeight(const Character& c) {
  const std::vector<Eigen::Isometry3d> rest = Fk(c.skeleton, c.rest);
  const Eigen::Matrix3d k = CanonicalAxes(c);
  double lowest = std::numeric_limits<double>::infinity();
  for (R r : {R::kLeftAnkle, R::kRightAnkle, R::kLeftToe, R::kRightToe}) lowest = std::min(lowest, (k * RolePosition(c, rest, r)).y());
  const double h = (k * RolePosition(c, rest, R::kHeadTop)).y() - lowest;
  return h > 0 ? h : 1;
}

Eigen::Matrix3d CanonicalAxes(const Character& character) {
  auto k = CanonicalFrame(character, Fk(character.skeleton, character.rest));
  return k.ok() ? *k : Eigen::Matrix3d::Identity();
}

double HipHeight(const Character& character) {
  auto p = Prepare(character);
  return p.ok() ? p->hip_height : 0;
}

StatusOr<rig::Clip> RetargetClip(const rig::Clip& clip, const Character& source, const Character& target, const RetargetOptions& options) {
  if (clip.skeleton.joints.size() != source.skeleton.joints.size()) {
    return InvalidArgumentError("retarget: the clip has " + std::to_string(clip.skeleton.joints.size()) + " joints, the source skeleton " +
                                std::to_string(source.skeleton.joints.size()));
  }
  GEOMOCAP_RETURN_IF_ERROR(clip.Validate().WithContext("retarget: source clip: "));
  auto ps = Prepare(source);
  if (!ps.ok()) return DataError("retarget: source rest pose: " + ps.status().message());
  auto pt = Prepare(target);
  if (!pt.ok()) return DataError("retarget: target rest pose: " + pt.status().message());
  const Eigen::Matrix3d& ks = ps->canonical;
  const Eigen::Matrix3d& kt = pt->canonical;
  const size_t nt = target.skeleton.joints.size();
  const size_t ns = source.skeleton.joints.size();

  // Per target joint: the source joint it follows and the fixed rotation that lines the rest
  // poses up (in target world axes), or a same-name source joint whose local turn it takes.
  struct Drive {
    int source = -1;
    Eigen::Quaterniond align = Eigen::Quaterniond::Identity();  // target world axes
    bool world = false;  // a mapped bone (world turn); else a same-name joint (local turn)
    // A trunk joint between two mapped ones (a third spine joint the source lacks): the share
    // `share` of the way from the turn of `from` (above) to that of `to` (below).
    int from = -1, to = -1;
    double share = 0;
  };
  std::vector<Drive> drive(nt);
  const Eigen::Matrix3d st = kt.transpose() * ks;  // source world axes -> target world axes (canonical in between)
  const Eigen::Quaterniond st_q(st);
  auto map_bone = [&](R carrier, std::optional<R> next) {
    const rig::ResolvedBonePoint& t = Role(target, carrier);
    const rig::ResolvedBonePoint& s = Role(source, carrier);
    if (t.end_site || s.end_site || t.joint < 0 || s.joint < 0) return;
    Drive& d = drive[static_cast<size_t>(t.joint)];
    if (d.world) return;  // two roles on one joint: the first (nearer the root) drives it
    d.source = s.joint;
    d.world = true;
    if (next) {
      const Eigen::Vector3d dt = RolePosition(target, pt->rest, *next) - RolePosition(target, pt->rest, carrier);
      const Eigen::Vector3d ds = st * (RolePosition(source, ps->rest, *next) - RolePosition(source, ps->rest, carrier));
      // A bone of no length (a chain that ends at the joint: no hand tip, no head top) has no
      // rest direction to line up; it turns as the source's does.
      if (dt.norm() > 1e-9 && ds.norm() > 1e-9) d.align = Eigen::Quaterniond::FromTwoVectors(dt, ds);
    }
  };
  map_bone(R::kHips, std::nullopt);
  for (const BoneSpec& b : kBones) map_bone(b.carrier, b.next);
  if (options.same_name_joints) {
    for (size_t j = 0; j < nt; ++j) {
      if (drive[j].world) continue;
      const int s = source.skeleton.FindJoint(target.skeleton.joints[j].name);
      if (s >= 0) drive[j].source = s;
    }
  }

  // A spine of more joints than the source's: the unmapped ones between two mapped trunk
  // joints share the turn between theirs by their place along the chain, so the bend spreads
  // over the spine instead of folding at the next mapped joint.
  std::vector<char> trunk(nt, 0);
  for (R r : {R::kHips, R::kSpine, R::kChest, R::kNeck, R::kHead}) {
    const rig::ResolvedBonePoint& p = Role(target, r);
    if (p.joint >= 0 && !p.end_site && drive[static_cast<size_t>(p.joint)].world) trunk[static_cast<size_t>(p.joint)] = 1;
  }
  std::vector<std::vector<int>> children(nt);
  for (size_t j = 1; j < nt; ++j) children[static_cast<size_t>(target.skeleton.joints[j].parent)].push_back(static_cast<int>(j));
  for (size_t j = 0; j < nt; ++j) {
    if (drive[j].world || drive[j].source >= 0) continue;
    int up = 1, from = target.skeleton.joints[j].parent;
    for (; from >= 0 && !trunk[static_cast<size_t>(from)]; from = target.skeleton.joints[static_cast<size_t>(from)].parent) ++up;
    if (from < 0) continue;
    // The nearest mapped trunk joint below, breadth first.
    int to = -1, down = 0;
    std::vector<int> level = {static_cast<int>(j)};
    for (int depth = 1; to < 0 && !level.empty(); ++depth) {
      std::vector<int> next;
      for (int k : level) {
        for (int c : children[static_cast<size_t>(k)]) {
          if (to < 0 && trunk[static_cast<size_t>(c)]) to = c, down = depth;
          next.push_back(c);
        }
      }
      level = std::move(next);
    }
    if (to < 0) continue;
    drive[j].from = from;
    drive[j].to = to;
    drive[j].share = static_cast<double>(up) / (up + down);
  }

  const int hips_t = Role(target, R::kHips).joint;
  const int hips_s = Role(source, R::kHips).joint;
  const double scale = options.scale_root_motion && ps->hip_height > 0 ? pt->hip_height / ps->hip_height : 1.0;
  rig::Clip out;
  out.skeleton = target.skeleton;
  out.frame_time_s = clip.frame_time_s;
  out.poses.reserve(clip.poses.size());
  std::vector<Eigen::Isometry3d> ws(ns);
  std::vector<Eigen::Quaterniond> wt(nt);
  std::vector<Eigen::Quaterniond> rest_ws(ns), rest_wt(nt);
  for (size_t j = 0; j < ns; ++j) rest_ws[j] = Eigen::Quaterniond(ps->rest[j].rotation());
  for (size_t j = 0; j < nt; ++j) rest_wt[j] = Eigen::Quaterniond(pt->rest[j].rotation());
  std::vector<Eigen::Quaterniond> turns(nt, Eigen::Quaterniond::Identity());
  for (const rig::Pose& pose : clip.poses) {
    rig::ComputeWorldTransforms(source.skeleton, pose, ws);
    rig::Pose p = target.rest;
    // The mapped bones' world turns first: a shared turn needs the one below it.
    for (size_t j = 0; j < nt; ++j) {
      if (!drive[j].world) continue;
      const size_t s = static_cast<size_t>(drive[j].source);
      turns[j] = st_q * (Eigen::Quaterniond(ws[s].rotation()) * rest_ws[s].conjugate()) * st_q.conjugate();
    }
    for (size_t j = 0; j < nt; ++j) {
      const int parent = target.skeleton.joints[j].parent;
      const Eigen::Quaterniond parent_world = parent < 0 ? Eigen::Quaterniond::Identity() : wt[static_cast<size_t>(parent)];
      const Drive& d = drive[j];
      if (d.world) {
        wt[j] = (turns[j] * d.align * rest_wt[j]).normalized();
        p.local_rotations[j] = (parent_world.conjugate() * wt[j]).normalized();
      } else if (d.from >= 0) {
        const Eigen::Quaterniond turn = turns[static_cast<size_t>(d.from)].slerp(d.share, turns[static_cast<size_t>(d.to)]);
        wt[j] = (turn * rest_wt[j]).normalized();
        p.local_rotations[j] = (parent_world.conjugate() * wt[j]).normalized();
      } else {
        if (d.source >= 0) {
          const size_t s = static_cast<size_t>(d.source);
          p.local_rotations[j] = (pose.local_rotations[s] * source.rest.local_rotations[s].conjugate() * target.rest.local_rotations[j]).normalized();
        }
        wt[j] = (parent_world * p.local_rotations[j]).normalized();
      }
    }
    // The hips where the source's are, scaled about the origin (on the ground: files stand
    // their subject on the plane through the origin, a BVH's rest pose need not), in the
    // target's axes.
    const Eigen::Vector3d hips_t_world = scale * (st * ws[static_cast<size_t>(hips_s)].translation());
    if (hips_t == 0) {
      p.root_translation = hips_t_world;
    } else {
      // The root is placed so that the hips land there: the chain from the root's frame to
      // the hips' origin, with this frame's rotations of the joints between.
      Eigen::Vector3d below = target.skeleton.joints[static_cast<size_t>(hips_t)].rest_offset;
      for (int j = target.skeleton.joints[static_cast<size_t>(hips_t)].parent; j > 0; j = target.skeleton.joints[static_cast<size_t>(j)].parent) {
        below = target.skeleton.joints[static_cast<size_t>(j)].rest_offset + p.local_rotations[static_cast<size_t>(j)] * below;
      }
      p.root_translation = hips_t_world - p.local_rotations[0] * below;
    }
    out.poses.push_back(std::move(p));
  }

  // Followers (IK helper bones) ride rigidly on their joints, as at rest: a per-joint
  // translation and rotation each frame.
  if (!target.followers.empty()) {
    std::vector<Eigen::Isometry3d> rest_rel(target.followers.size());
    for (size_t k = 0; k < target.followers.size(); ++k) {
      const Follower& fl = target.followers[k];
      rest_rel[k] = pt->rest[static_cast<size_t>(fl.follows)].inverse() * pt->rest[static_cast<size_t>(fl.joint)];
    }
    std::vector<Eigen::Isometry3d> w(nt);
    for (rig::Pose& p : out.poses) {
      p.local_translations.resize(nt);
      for (size_t j = 0; j < nt; ++j) p.local_translations[j] = target.skeleton.joints[j].rest_offset;
      p.local_translations[0] = p.root_translation;
      for (size_t k = 0; k < target.followers.size(); ++k) {
        const Follower& fl = target.followers[k];
        rig::ComputeWorldTransforms(target.skeleton, p, w);
        const Eigen::Isometry3d want = w[static_cast<size_t>(fl.follows)] * rest_rel[k];
        const int parent = target.skeleton.joints[static_cast<size_t>(fl.joint)].parent;
        const Eigen::Isometry3d local = parent < 0 ? want : w[static_cast<size_t>(parent)].inverse() * want;
        if (fl.joint == 0) {
          p.root_translation = local.translation();
        }
        p.local_translations[static_cast<size_t>(fl.joint)] = local.translation();
        p.local_rotations[static_cast<size_t>(fl.joint)] = Eigen::Quaterniond(local.rotation()).normalized();
      }
    }
  }

  if (options.ground_feet) {
    // The target's lowest foot point against the source's, scaled, in the source's contacts.
    const std::vector<Contact> contacts = DetectFootContacts(clip, source);
    const double up_scale = options.scale_root_motion ? scale : 1.0;
    auto lowest = [&](const Character& c, const Eigen::Matrix3d& k, const std::vector<Eigen::Isometry3d>& world, int side) {
      double y = std::numeric_limits<double>::infinity();
      for (R r : side == 0 ? std::array<R, 2>{R::kLeftToe, R::kLeftAnkle} : std::array<R, 2>{R::kRightToe, R::kRightAnkle}) {
        y = std::min(y, (k * RolePosition(c, world, r)).y());
      }
      return y;
    };
    std::vector<double> gap;
    std::vector<Eigen::Isometry3d> wsrc(ns), wtgt(nt);
    auto add = [&](int f, int side) {
      rig::ComputeWorldTransforms(source.skeleton, clip.poses[static_cast<size_t>(f)], wsrc);
      rig::ComputeWorldTransforms(target.skeleton, out.poses[static_cast<size_t>(f)], wtgt);
      gap.push_back(up_scale * lowest(source, ks, wsrc, side) - lowest(target, kt, wtgt, side));
    };
    for (const Contact& c : contacts) {
      for (int f = c.begin; f < c.end; ++f) add(f, c.side);
    }
    if (gap.empty()) {
      for (int f = 0; f < clip.num_frames(); ++f) {
        for (int side = 0; side < 2; ++side) add(f, side);
      }
    }
    if (!gap.empty()) {
      std::nth_element(gap.begin(), gap.begin() + static_cast<long>(gap.size() / 2), gap.end());
      const Eigen::Vector3d shift = gap[gap.size() / 2] * kt.row(1).transpose();
      for (rig::Pose& p : out.poses) {
        p.root_translation += shift;
        if (!p.local_translations.empty()) p.local_translations[0] = p.root_translation;
      }
    }
  }
  return out;
}

}  // namespace geomocap::retarget
