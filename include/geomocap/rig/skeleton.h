// The joint hierarchy shared by IK, animation, retargeting and the exporters.
//
// A skeleton is a flat array of joints in topological order (every parent before its
// children, the root first), like ozz-animation's runtime skeleton: forward kinematics is then
// one forward loop with no recursion and no lookup, and a joint index is a stable id for poses,
// bone maps and per-joint tables.
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/core/status.h"

namespace geomocap::rig {

// The six Euler orders, named by the order in which the rotation channels are LISTED in a BVH
// file. For kZXY (channels "Zrotation Xrotation Yrotation") the local rotation is
// R = Rz * Rx * Ry: the rotations are composed left to right as listed, i.e. intrinsic
// rotations about the moving axes Z, then X', then Y'' (equivalently, applied to a vector
// right to left: Y first). This is the Biovision convention that Blender, MotionBuilder and
// assimp follow.
enum class RotationOrder { kXYZ, kXZY, kYXZ, kYZX, kZXY, kZYX };

// "XYZ", "ZXY", ...: the listing order.
const char* RotationOrderName(RotationOrder order);
// The inverse of RotationOrderName; false (and `order` untouched) for anything else.
bool ParseRotationOrder(std::string_view name, RotationOrder* order);
// The axes (0 = X, 1 = Y, 2 = Z) in listing order: {2, 0, 1} for kZXY. Inline: forward
// kinematics' Jacobian asks for it per joint per evaluation.
constexpr std::array<int, 3> RotationAxes(RotationOrder order) {
  constexpr std::array<int, 3> kAxes[6] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  return kAxes[static_cast<int>(order)];
}

// The rotation for Euler angles `angles_rad` indexed by AXIS (x(), y(), z() are the angles
// about X, Y and Z, radians), composed in `order` as documented above.
Eigen::Quaterniond EulerToQuaternion(const Eigen::Vector3d& angles_rad, RotationOrder order);

// The Euler angles (by axis, radians) of `q` in `order`: the inverse of EulerToQuaternion,
// the solution nearest `near` (either of the two triples, each angle unwrapped toward `near`;
// at gimbal lock, where the first and last angles trade off, the split nearest `near`), so a
// sequence decomposed with each frame's `near` the previous answer has no jumps.
Eigen::Vector3d QuaternionToEuler(const Eigen::Quaterniond& q, RotationOrder order, const Eigen::Vector3d& near = Eigen::Vector3d::Zero());

struct Joint {
  std::string name;  // unique, non-empty; kept as in the file ("mixamorig:Hips")
  int parent = -1;   // index of the parent joint, < own index; -1 for the root only
  Eigen::Vector3d rest_offset = Eigen::Vector3d::Zero();  // joint origin in the parent's frame,
                                                          // in the file's units (BVH OFFSET)
  RotationOrder rotation_order = RotationOrder::kZXY;     // how Euler channels compose (BVH listing)
  // Offset of the BVH "End Site" below this joint, in this joint's frame and the file's units;
  // absent when the joint has none. Kept so that leaf bones (head top, toe tips, finger tips)
  // have a length and a direction, which IK targets and exporters need.
  std::optional<Eigen::Vector3d> end_site;
};

// The most joints and the deepest nesting (the root is depth 1) that every skeleton reader
// accepts: BVH, rig JSON, glTF/VRM, FBX and Collada (through assimp). The largest real rigs
// (full fingers and a face) have a few hundred joints and are under 20 deep; past these a file
// is hostile or corrupt, and refusing it bounds what reading, kinematics and IK may cost.
inline constexpr int kMaxSkeletonJoints = 1024;
inline constexpr int kMaxSkeletonDepth = 256;

struct Skeleton {
  std::vector<Joint> joints;  // topological order, joints[0] is the single root

  int num_joints() const { return static_cast<int>(joints.size()); }

  // Index of the joint named `name` (exact, case-sensitive match), or -1. Linear: meant for
  // set-up code (bone maps, tests), not for per-frame loops.
  int FindJoint(std::string_view name) const;

  // Ok, or InvalidArgument naming the first offending joint: no joints, an empty or duplicate
  // name, a root that is not joint 0 or a second root, a parent that is not before its child
  // (topological order), a non-finite rest offset or End Site offset.
  Status Validate() const;
};

}  // namespace geomocap::rig
