// Rig files (rigs/*.json) and bone maps (rigs/maps/*.json): the data that lets every later stage
// (synth, IK, retargeting) run on any skeleton. rigs/README.md documents every key and unit.
//
// A rig file is our own skeleton definition: joints with a parent, a rest offset as a FRACTION
// OF BODY HEIGHT (DESIGN.md: the same rig serves any subject, scaled by their height), a
// rotation order and per-axis joint limits in degrees (thesis 4.2, Table 4.1). A bone map names,
// for each skeleton role the pipeline knows (head, wrists, ankles...), the joint of one
// particular skeleton (CMU, Mixamo, Bandai-Namco...) that plays it, so that code written against
// roles runs on any of them.
//
// Never throws: nlohmann_json errors become DataError naming the file and the field.
#pragma once

#include <array>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geomocap/core/status.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::rig {

// Per-axis rotation limits of one joint, degrees, about the joint's local X, Y and Z axes (the
// Euler angles of its rotation order). min <= max per axis; [0, 0] locks an axis.
struct JointLimits {
  Eigen::Vector3d min_deg = Eigen::Vector3d::Constant(-180);
  Eigen::Vector3d max_deg = Eigen::Vector3d::Constant(180);
};

struct RigDefinition {
  std::string name;                 // "vitruvian"
  int version = 1;                  // the file's "version"
  Skeleton skeleton;                // rest offsets in fractions of body height
  std::vector<JointLimits> limits;  // parallel to skeleton.joints
  // Parallel to skeleton.joints: how strongly IK holds the joint at its rest angles, relative
  // to the others (the file's "stiffness", default 1). A wrist stiffer than the elbow keeps the
  // hand in line with the forearm unless a target needs it bent.
  std::vector<double> stiffness;
};

// Reads a rig file. NotFound when the file cannot be opened; DataError naming the file and the
// field otherwise: not JSON, a missing or wrong-typed key, a missing "parent" (only the first
// joint may have null), an unknown parent or one listed after its child (a cycle cannot be
// written otherwise), a duplicate name, a non-finite number, min > max, an unknown rotation order.
StatusOr<RigDefinition> LoadRigJson(const std::filesystem::path& path);
// The same from text in memory; `name` stands for the file in messages.
StatusOr<RigDefinition> ParseRigJson(std::string_view text, const std::string& name);

// A joint-limit table swapped into a rig (rigs/limits/*.json other than the thesis's own
// table): {"version": 1, "joints": {"<joint>": {"x": [min, max], ...}}}, degrees; listed axes
// replace the rig's, the rest stay. DataError naming the file, the joint and the field (an
// unknown joint or axis, min > max, beyond +-360); on error the rig is left unchanged.
Status ApplyLimitsJson(std::string_view text, const std::string& name, RigDefinition* rig);
Status ApplyLimitsJsonFile(const std::filesystem::path& path, RigDefinition* rig);

// Skeleton roles, the joints every human rig has in some form. Hand tips, the head top and toe
// tips are often End Sites rather than joints (BonePoint::end_site).
enum class BoneRole {
  kHips, kSpine, kChest, kNeck, kHead, kHeadTop,
  kLeftShoulder, kLeftElbow, kLeftWrist, kLeftHandTip,
  kRightShoulder, kRightElbow, kRightWrist, kRightHandTip,
  kLeftHip, kLeftKnee, kLeftAnkle, kLeftToe,
  kRightHip, kRightKnee, kRightAnkle, kRightToe,
};
inline constexpr int kNumBoneRoles = 22;

// "hips", "spine", ..., "left_hand_tip", ..., "right_toe": the keys of a bone map file.
const char* BoneRoleName(BoneRole role);

// Where a role sits on a skeleton: a joint's origin, or the End Site below it.
struct BonePoint {
  std::string joint;      // joint name as in the skeleton
  bool end_site = false;  // true: the End Site of `joint`, not its origin
};

// A signed world axis of a file: +X, -Y, ... as a unit vector.
struct BoneMap {
  std::string name;  // "cmu"
  int version = 1;
  // Per role, candidates in order: the first that the skeleton has is used, so that one map
  // covers a family of files (CMU conversions end the hand in LFingers or LeftHandIndex1).
  std::array<std::vector<BonePoint>, kNumBoneRoles> roles;
  // The file's up axis and the direction the subject faces in its rest pose, in file axes.
  // BVH is Y up by convention but not by rule; these let the renderer stand the subject up and
  // turn them toward the front camera (+Z, DESIGN.md) without guessing.
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
};

// Reads a bone map file. Errors as LoadRigJson, naming the role ("roles.left_wrist").
StatusOr<BoneMap> LoadBoneMapJson(const std::filesystem::path& path);
StatusOr<BoneMap> ParseBoneMapJson(std::string_view text, const std::string& name);

// A bone map resolved against one skeleton: joint indices.
struct ResolvedBonePoint {
  int joint = -1;
  bool end_site = false;
};
using ResolvedBoneMap = std::array<ResolvedBonePoint, kNumBoneRoles>;

// Resolves every role to its first candidate present in the skeleton. NotFound naming the role
// and the joints when none is present, DataError when an End Site is asked for on a joint
// that has none.
StatusOr<ResolvedBoneMap> ResolveBoneMap(const BoneMap& map, const Skeleton& skeleton);

// Where a resolved role sits given the joints' world transforms (`world`, one per joint of `s`,
// as ComputeWorldTransforms gives them): the joint's origin, or its End Site when the role asks
// for it and the joint has one. Same units and frame as `world`.
Eigen::Vector3d RolePosition(const Skeleton& s, std::span<const Eigen::Isometry3d> world, const ResolvedBonePoint& p);

}  // namespace geomocap::rig
