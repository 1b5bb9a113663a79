// Collada (.dae) export of a clip through assimp's Collada exporter: for tools that take neither
// BVH nor glTF (older DCC pipelines). FBX has its own writer (fbx_writer.h): assimp 5.2.5's
// binary FBX opens in no reader (its own and Blender's refuse it, three.js reads its ticks as
// seconds) and its ASCII FBX Blender refuses.
//
// The scene: a root node "Scene" holding export_skeleton.h's joints as a node hierarchy (the
// rest pose as each node's transform, with the bone frames; End Sites as leaf nodes
// "<joint>_End"; the names every format writes) and,
// unless asked not to, the capsule body (body_mesh.h) as a skinned mesh with one bone per
// skeleton node; one animation with a position and a rotation key per frame on every joint.
// Metres, Y up, the subject facing +Z (DESIGN.md's frame, which both formats can declare).
//
// What round-trips through assimp's own importer (tests/exporters/assimp_writer_test.cc): the
// node hierarchy, the skinned mesh and every frame's joint positions. docs/EXPORT.md has the
// table.
#pragma once

#include <filesystem>
#include <string>

#include "geomocap/core/status.h"
#include "geomocap/exporters/body_mesh.h"
#include "geomocap/exporters/export_skeleton.h"
#include "geomocap/exporters/joint_names.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::exporters {

struct AssimpExportOptions {
  BoneNames names = BoneNames::kRetarget;
  const rig::BoneMap* map = nullptr;  // the clip skeleton's roles: names and the body's radii
  BoneAxes bone_axes = BoneAxes::kBlender;  // the nodes' rest rotations (export_skeleton.h)
  bool body_mesh = true;
  BodyMeshOptions mesh;
  std::string animation_name = "capture";
};

// Collada, to a name ending in ".dae". Written atomically: on any error nothing is left at
// `path`. InvalidArgument naming the problem for an invalid clip, no frames or another
// extension (".fbx": use WriteFbx); IoError with assimp's message when its exporter fails.
Status WriteAssimpScene(const std::filesystem::path& path, const rig::Clip& clip, const AssimpExportOptions& options = {});

}  // namespace geomocap::exporters
