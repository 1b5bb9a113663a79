// Binary FBX (version 7400) export of a clip, written by our own encoder of the documented
// binary layout: what Blender, Unity, Unreal, Maya and three.js's FBXLoader import by default.
// (Debian 12's assimp 5.2.5 writes binary FBX that no reader opens, its own and Blender's
// included; its ASCII FBX, which Blender refuses, says 24 fps and a one-second span whatever
// the clip, and turns each key's quaternion into Euler angles on its own, so its curves jump by
// 180 and 360 degrees: docs/EXPORT.md has the measurements.)
//
//   skeleton   export_skeleton.h's joints as LimbNode models (each with its NodeAttribute), the
//              rest pose as their Lcl Translation / Lcl Rotation, bone frames along the bones
//              (BoneAxes::kBlender) so Blender's importer builds the bones its BVH and glTF
//              importers build
//   body       the capsule body (body_mesh.h) as a Mesh model and Geometry (triangles, normals
//              by vertex, one Phong material), a Skin deformer with one Cluster per joint that
//              carries weight (Transform and TransformLink the bind matrices), and a BindPose
//              of every joint
//   animation  one AnimationStack (named `animation_name`) and layer; per joint a rotation
//              curve node with X, Y and Z curves in degrees, one linear key a frame, unwrapped
//              (each frame's angles the triple nearest the previous frame's, so no curve jumps
//              by 180 or 360 degrees between keys) in the Euler order whose curves step least
//              from key to key for that joint (its RotationOrder: away from gimbal lock); the root's
//              translation curves (every joint's, when the clip animates them); key k at
//              exactly k / rate in FBX time (1/46186158000 s)
//   settings   GlobalSettings: Y up, the subject facing +Z, X to its left (FBX's own default
//              axes, which Blender converts to Z up facing -Y); UnitScaleFactor from the unit
//              (1 for centimetres, 100 for metres); TimeMode the clip's rate (30 fps: 6, 24: 11,
//              25: 10, 60: 3, ...; another rate: custom, with CustomFrameRate), TimeSpanStart 0,
//              TimeSpanStop and the stack's LocalStop the time of the last frame
//
// The clip is in DESIGN.md's frame (metres, Y up, facing +Z); positions are scaled to the unit.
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

struct FbxExportOptions {
  BoneNames names = BoneNames::kRetarget;
  const rig::BoneMap* map = nullptr;  // the clip skeleton's roles: names and the body's radii
  BoneAxes bone_axes = BoneAxes::kBlender;
  bool body_mesh = true;
  BodyMeshOptions mesh;
  std::string animation_name = "capture";
  // The file's unit in units per metre: 100 centimetres (FBX's own, what Unreal and Maya work
  // in), 1 metres (Blender's, Unity's). Readers that apply UnitScaleFactor show the same height
  // either way; three.js's FBXLoader keeps the numbers as they are.
  double units_per_metre = 100;
};

// The file's bytes. InvalidArgument naming the problem: an invalid clip (rig::Clip::Validate),
// no frames, a unit that is not positive and finite, more joints than 2^31.
StatusOr<std::string> FormatFbx(const rig::Clip& clip, const FbxExportOptions& options);

// FormatFbx written atomically to `path` (any name; ".fbx" by convention): on any error nothing
// is left at `path`.
Status WriteFbx(const std::filesystem::path& path, const rig::Clip& clip, const FbxExportOptions& options);

// The FBX TimeMode of a frame rate (6 for 30 fps, ...), or 14 (custom) when it is none of
// FBX's named rates.
int FbxTimeMode(double frame_rate_hz);

}  // namespace geomocap::exporters
