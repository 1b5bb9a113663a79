// Collada (.dae) and FBX (.fbx) export of a clip through assimp's exporters: for tools that
// take neither BVH nor glTF (older DCC pipelines, game-engine importers that want FBX).
//
// The scene: a root node "Scene" holding the skeleton's node hierarchy (the rest pose as each
// node's transform, End Sites as leaf nodes "<joint>_End", names from ExportJointNames) and,
// unless asked not to, the capsule body (body_mesh.h) as a skinned mesh with one bone per
// skeleton node; one animation with a position and a rotation key per frame on every joint.
// Metres, Y up, the subject facing +Z (DESIGN.md's frame, which both formats can declare).
//
// What round-trips through assimp's own importer (tests/exporters/assimp_writer_test.cc): the
// node hierarchy, the skinned mesh and every frame's joint positions, for both. FBX is written
// as ASCII FBX, in centimetres: Debian 12's assimp writes binary FBX that no reader opens
// (assimp issue #4686), and Blender's FBX importer reads binary only, so for Blender use the
// GLB or the BVH; tools built on Autodesk's FBX SDK (Unity, Unreal, Maya, MotionBuilder) read
// ASCII FBX. The FBX take lasts whole seconds, rounded up (assimp's writer truncates it, and
// its reader drops keys past the end); the last key holds to the end. docs/EXPORT.md has the
// table.
#pragma once

#include <filesystem>
#include <string>

#include "geomocap/core/status.h"
#include "geomocap/exporters/body_mesh.h"
#include "geomocap/exporters/joint_names.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::exporters {

struct AssimpExportOptions {
  BoneNames names = BoneNames::kRetarget;
  const rig::BoneMap* map = nullptr;  // the clip skeleton's roles: names and the body's radii
  bool body_mesh = true;
  BodyMeshOptions mesh;
  std::string animation_name = "capture";
};

// The format from the extension: ".dae" Collada, ".fbx" ASCII FBX. Written atomically: on
// any error nothing is left at `path`. InvalidArgument naming the problem for an invalid clip,
// no frames or another extension; IoError with assimp's message when its exporter fails.
Status WriteAssimpScene(const std::filesystem::path& path, const rig::Clip& clip, const AssimpExportOptions& options = {});

}  // namespace geomocap::exporters
