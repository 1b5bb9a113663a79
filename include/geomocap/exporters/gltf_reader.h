// glTF 2.0 / GLB in: a skin's joints as a Skeleton and one animation sampled as a Clip. Reads
// our exports back in the round-trip tests, and anyone's avatars and clips for retargeting.
//
// The skeleton is the first skin's joints (or, for a file without a skin, the hierarchy under
// the first animated node's topmost ancestor), in depth-first order from its single root. A
// joint's rest offset is its node's default translation; its default rotation is the pose's
// rotation where no channel animates it (so a file whose bind pose has rotations reads back
// with them in every frame, and forward kinematics gives the file's world positions). The
// root's non-joint ancestors (an "Armature" node) are folded into the root, with a uniform
// scale applied to every offset and translation.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"

namespace geomocap::exporters {

struct GltfReadOptions {
  int animation = 0;          // which animation
  double frame_rate_hz = 0;   // the clip's rate; 0: from the animation's own key spacing (the median step)
};

struct GltfClip {
  rig::Clip clip;
  std::vector<int> joint_nodes;       // joint -> node index in the file
  std::vector<std::string> warnings;  // what was read approximately or ignored (CUBICSPLINE tangents, a second skin)
};

// NotFound/IoError naming the file when it cannot be read; DataError naming the file and the
// object: no skin and no animation, an animation index out of range, a skin whose joints have
// more than one root, a non-uniform scale, a sampler whose accessors do not match.
StatusOr<GltfClip> ReadGltfClip(const std::filesystem::path& path, const GltfReadOptions& options = {});

}  // namespace geomocap::exporters
