// FBX, Collada and the other formats assimp imports, in: a skeleton and one animation sampled
// as a Clip, for retargeting (the ProAnimationBank FBX/DAE clips, anyone's FBX avatars).
//
// The skeleton is the node tree under the topmost node that a mesh's bones or the animation's
// channels name (with the nodes between them), depth first; FBX pivots are not split into
// assimp's "$AssimpFbx$" helper nodes. Rest offsets and rotations are the nodes' transforms;
// the root's ancestors are folded in, their uniform scale applied to every offset (FBX files
// in centimetres under a 0.01 node come out in metres). Keys are sampled at the animation's
// own rate (its key spacing), linearly, rotations by slerp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"

namespace geomocap::exporters {

struct AssimpClip {
  rig::Clip clip;  // one rest frame when the file has no animation
  rig::Pose rest;  // the nodes' own transforms
  bool animated = false;
  std::vector<std::string> warnings;
};

// NotFound/DataError naming the file: unreadable by assimp, no bones and no animation, a
// non-uniform scale above the skeleton, an animation index out of range.
StatusOr<AssimpClip> ReadAssimpClip(const std::filesystem::path& path, int animation = 0);

}  // namespace geomocap::exporters
