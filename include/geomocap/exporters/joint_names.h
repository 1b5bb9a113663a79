// The joint names every exporter writes: by role (the names retargeters recognise) or the
// skeleton's own, made safe for every format and unique.
#pragma once

#include <string>
#include <vector>

#include "geomocap/rig/rig_json.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::exporters {

enum class BoneNames {
  kRig,       // the skeleton's own names (characters outside [A-Za-z0-9_-] become '_')
  kRetarget,  // by role: Hips, Spine, Spine1, Neck, Head, LeftArm, LeftForeArm, LeftHand,
              // LeftUpLeg, LeftLeg, LeftFoot ... (the names Mixamo, Blender's and
              // MotionBuilder's retargeters recognise); the tips, leaf joints, HeadTop_End,
              // LeftHandTip_End, LeftToe_End (Mixamo's "_End" leaves); joints without a role
              // keep their own
};

// A role's name under kRetarget; `leaf`: the joint has no child (a toe that is a tip is
// LeftToe_End, one with a child LeftToeBase, as in Mixamo's rigs).
const char* RetargetBoneName(rig::BoneRole role, bool leaf);

// One name per joint of `skeleton`: only [A-Za-z0-9_-] (':' '.' '[' and spaces break BVH
// readers and retargeters), unique ("_2", "_3" appended to repeats); with `avoid_root`, never
// "root" in any case ("root_joint": glTF importers, Blender's among them, take a node of that
// name for the scene's own and drop or merge it). kRetarget
// needs `map` (the skeleton's roles, e.g. rigs/maps/vitruvian.json); without one, or when it
// does not resolve on `skeleton`, every joint keeps its own name.
std::vector<std::string> ExportJointNames(const rig::Skeleton& skeleton, BoneNames names, const rig::BoneMap* map,
                                          bool avoid_root = false);

}  // namespace geomocap::exporters
