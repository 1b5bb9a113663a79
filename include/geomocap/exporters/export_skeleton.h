// One skeleton for every format: the joints, names, leaf joints and bone axes that the BVH,
// glTF, FBX and Collada writers all write, so that a mapping made on one import finds the same
// bones on another.
//
//   joints      the clip's joints, in its order, then one leaf joint per End Site of a non-zero
//               offset, named "<joint>_End" (or the End Site's role name: HeadTop_End ...).
//               Every format writes every one of them as a joint (a BVH leaf JOINT closes with a
//               zero End Site, as Mixamo's BVH files do), so each reader sees the same names and
//               the same count
//   names       ExportJointNames: by role or the rig's own, [A-Za-z0-9_-], unique, never "root"
//   bone axes   each joint's frame at rest (kBlender): the frame Blender's BVH importer gives
//               the bone, computed in the file's Y-up axes: the bone's +Y from the joint to its
//               tail (the only child, else the mean of the children; a leaf, or a tail closer
//               than 1 mm, points +Y), rolled as Blender's roll 0 (the shortest turn from +Y;
//               from -Y the half turn about Z). glTF, FBX and Collada carry it as the nodes' rest
//               rotations (Collada also as Blender's bone extras: its importer ignores the
//               joints' rotations), and Blender's importers build their bones along a node's +Y
//               (FBX), toward its children from its frame (glTF) or from the extras (Collada),
//               so the four imports agree bone for bone, roll included (blender_same_skeleton;
//               docs/EXPORT.md). A BVH carries no frames: its readers derive them from the
//               offsets, which is what kBlender reproduces.
//               kWorld: every frame the world's axes (rest rotations all identity)
//
// The clip's local rotations are in world-aligned joint frames (rig/pose.h: rest = identity);
// with bone frames N, a joint's rotation in the file is N_parent^-1 R N_joint and its offset
// N_parent^-1 t, so every joint's world position is unchanged.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geomocap/exporters/joint_names.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::exporters {

enum class BoneAxes {
  kBlender,  // frames along the bones, as Blender's BVH importer makes them (above)
  kWorld,    // every frame the world's axes
};

struct ExportJoint {
  std::string name;
  int parent = -1;  // index into ExportSkeleton::joints; -1 for the root
  int joint = -1;   // the clip's joint; -1 for a leaf made from an End Site
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();      // rest offset in world-aligned axes (clip units)
  Eigen::Vector3d rest_world = Eigen::Vector3d::Zero();  // rest position (clip units)
  Eigen::Quaterniond frame = Eigen::Quaterniond::Identity();  // rest world rotation: the bone's axes
  // The bone's tail at rest, from the joint, world-aligned axes (clip units): where Blender's BVH
  // importer puts it (the mean of the children's offsets; 0.1 units up for a leaf, or when that
  // mean is under 1e-3 units). kBlender frames point +Y along it.
  Eigen::Vector3d tail = Eigen::Vector3d(0, 0.1, 0);
};

struct ExportSkeleton {
  // joints[j] is the clip's joint j for j < the clip's joint count; End Site leaves follow.
  std::vector<ExportJoint> joints;
  std::vector<std::vector<int>> children;  // per joint, increasing

  int size() const { return static_cast<int>(joints.size()); }
  // A joint's rotation in the file (relative to its parent's frame) for the clip's local
  // rotation `local` (identity for an End Site leaf).
  Eigen::Quaterniond FileRotation(int j, const Eigen::Quaterniond& local) const;
  // A translation in the parent's world-aligned axes (an offset, a per-joint translation) as the
  // file's node translation; for the root, the world position itself.
  Eigen::Vector3d FileTranslation(int j, const Eigen::Vector3d& t) const;
  // The rest pose in the file: FileRotation(j, identity), FileTranslation(j, offset).
  Eigen::Quaterniond RestRotation(int j) const;
  Eigen::Vector3d RestTranslation(int j) const { return FileTranslation(j, joints[static_cast<size_t>(j)].offset); }
};

// The skeleton of `skeleton` as every writer writes it. `map` as ExportJointNames (may be
// null). Expects a skeleton that passed Validate().
ExportSkeleton MakeExportSkeleton(const rig::Skeleton& skeleton, BoneNames names, const rig::BoneMap* map,
                                  BoneAxes axes = BoneAxes::kBlender);

// Blender's bone matrix for a bone along `direction` with roll 0 (its +Y along `direction`): the
// shortest turn from +Y, the half turn about Z from -Y. `direction` need not be unit; zero: identity.
Eigen::Quaterniond BlenderRollZeroFrame(const Eigen::Vector3d& direction);

}  // namespace geomocap::exporters
