// glTF 2.0 / GLB in: a skin's joints as a Skeleton and one animation sampled as a Clip. Reads
// our exports back in the round-trip tests, and anyone's avatars and clips for retargeting.
//
// The skeleton is the first skin's joints (for a file without a skin: a VRM humanoid's hips
// and what hangs below them, else the hierarchy under the first animated node's topmost
// ancestor), in depth-first order from its single root. A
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

#include <Eigen/Geometry>

namespace geomocap::exporters {

struct GltfReadOptions {
  int animation = 0;          // which animation
  double frame_rate_hz = 0;   // the clip's rate; 0: from the animation's own key spacing (the median step)
};

struct GltfClip {
  rig::Clip clip;
  // The nodes' default TRS as a pose (the bind pose of most avatars): retargeting's rest pose.
  rig::Pose rest;
  std::vector<int> joint_nodes;       // joint -> node index in the file
  std::string animation_name;         // the animation read ("" for none, or an unnamed one)
  // The root's non-joint ancestors folded into the clip: a point x in the root's parent frame
  // is at above * (above_scale * x) in the clip's frame. Writers going back into the file
  // undo it (WriteGltfWithAnimation).
  Eigen::Isometry3d above = Eigen::Isometry3d::Identity();
  double above_scale = 1;
  // A VRM humanoid's bones (VRMC_vrm, VRMC_vrm_animation): VRM bone name ("hips",
  // "leftUpperArm", ...) -> joint; empty for other files.
  std::vector<std::pair<std::string, int>> humanoid;
  std::vector<std::string> warnings;  // what was read approximately or ignored (CUBICSPLINE tangents, a second skin, morph targets)
};

// NotFound/IoError naming the file when it cannot be read; DataError naming the file and the
// object: no skin and no animation, an animation index out of range, a skin whose joints have
// more than one root, a non-uniform scale, a sampler whose accessors do not match.
StatusOr<GltfClip> ReadGltfClip(const std::filesystem::path& path, const GltfReadOptions& options = {});

}  // namespace geomocap::exporters

namespace geomocap::exporters {

// What the avatar's animations become when a clip is added (WriteGltfWithAnimation).
enum class ExistingClips {
  kKeep,     // the new clip first, the avatar's own after it
  kReplace,  // the new clip alone (the old ones' keys stay in the buffer, unreferenced)
};

// `avatar` (a .glb, or a .gltf whose buffers are one .bin or embedded) written to `out` as a
// GLB with `clip` added as the animation named `name`, the FIRST of the file's animations (what
// three.js's `animations[0]` and Blender's importer, which makes the first its active action,
// play), the avatar's own after it or, with kReplace, dropped: one rotation channel per joint
// and the root's translation (and per-joint translations when the clip has them) on the nodes
// `read` maps the joints to. Everything else — meshes, skins, materials, textures and every byte
// of the existing buffer data — is kept; the new data is appended after it. `read` is the avatar
// as ReadGltfClip read it (its skeleton is the clip's). Written atomically. Errors name the file:
// unreadable, a clip on another skeleton, several buffers.
Status WriteGltfWithAnimation(const std::filesystem::path& avatar, const GltfClip& read, const rig::Clip& clip, const std::string& name,
                              const std::filesystem::path& out, ExistingClips existing = ExistingClips::kKeep);

}  // namespace geomocap::exporters
