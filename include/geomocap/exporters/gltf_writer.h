// glTF 2.0 export of a clip (issue "Exporters"): what three.js, Babylon.js, Blender, Godot and
// every glTF viewer play.
//
//   nodes      export_skeleton.h's joints (one per joint, then a leaf node per End Site,
//              "<joint>_End", so the last bones keep their length), in a hierarchy, the rest
//              pose as each node's default translation and rotation (the bone frames,
//              BoneAxes::kBlender: Blender's glTF importer then builds the bones its BVH and FBX
//              importers build; never `matrix`), names unique, ASCII-safe, none called "root"
//   skin       every node of the skeleton, inverseBindMatrices the inverses of the rest world
//              matrices ([R t] -> [R^T -R^T t]); written without a body too (Blender makes an
//              armature of it)
//   mesh       a generated capsule body (body_mesh.h) skinned to the joints, 4 joints a
//              vertex (UNSIGNED_BYTE, UNSIGNED_SHORT above 256 joints), FLOAT weights summing
//              to 1, POSITION min/max, NORMAL, one material; its node at the scene root
//   animation  one clip: the root's translation, every joint's rotation in its bone frame (unit quaternions,
//              consecutive keys with a positive dot product), per-joint translations when the
//              clip animates them; LINEAR; key k at exactly k * frame time; optional key
//              reduction within a bound (key_reduction.h); the clip's per-joint confidence in
//              the animation's extras ("geomocap": {"confidence": ...})
//   container  .glb (one binary file) or .gltf with a .bin beside it
//
// The clip is in DESIGN.md's frame, which is glTF's: metres, Y up, the subject facing +Z
// (toward a default camera). No axis change, no extension.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "geomocap/core/status.h"
#include "geomocap/exporters/byte_sink.h"
#include "geomocap/exporters/body_mesh.h"
#include "geomocap/exporters/export_skeleton.h"
#include "geomocap/exporters/joint_names.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::exporters {

struct GltfExportOptions {
  BoneNames names = BoneNames::kRetarget;
  const rig::BoneMap* map = nullptr;  // the clip skeleton's roles: names and the body's radii
  BoneAxes bone_axes = BoneAxes::kBlender;  // kWorld: every rest rotation identity
  bool body_mesh = true;              // false: nodes and animation only (no skin, no mesh)
  BodyMeshOptions mesh;
  std::string animation_name = "capture";
  // Key reduction bounds; 0 keeps a key every frame. Rotations in degrees, translations in
  // metres (the clip's unit).
  double rotation_tolerance_deg = 0;
  double translation_tolerance_m = 0;
};

enum class GltfContainer { kGlb, kGltf };

struct GltfFile {
  std::string main;  // the .glb, or the .gltf's JSON
  std::string bin;   // kGltf: the .bin's bytes (named in the JSON by `bin_name`); kGlb: empty
  long keys = 0;           // animation keys written, summed over channels
  long keys_every_frame = 0;  // what the same channels cost without reduction
};

// InvalidArgument naming the problem: an invalid clip (rig::Clip::Validate: a non-finite
// value, a duplicate joint name, a confidence table of the wrong size ...), no frames, a
// negative tolerance, more than 65536 joints. `bin_name` is the .bin's name as the .gltf
// refers to it (kGltf only).
StatusOr<GltfFile> FormatGltf(const rig::Clip& clip, const GltfExportOptions& options, GltfContainer container,
                              const std::string& bin_name = "");

// FormatGltf(kGlb)'s bytes handed to `sink` in pieces, so that a long clip's GLB is never whole
// in memory (docs/PERFORMANCE.md, "Long inputs"): the JSON chunk is serialised without the
// per-frame confidence table, which is then written straight from the clip, and the model is
// built twice, once to measure the binary chunk and once to write it (a GLB gives both chunks'
// lengths before their bytes). The same bytes and errors as FormatGltf(kGlb); on an error
// nothing has been handed to `sink`. `written`, when given, gets the key counts (`main` empty).
Status StreamGlb(const rig::Clip& clip, const GltfExportOptions& options, const ByteSink& sink, GltfFile* written = nullptr);

// FormatGltf written atomically to `path`: ".glb" (any case) a GLB, ".gltf" a .gltf with its
// .bin beside it (`path` with the extension .bin); anything else InvalidArgument. On any error
// nothing is left at `path` (nor at the .bin). `written`, when given, gets the file's stats.
Status WriteGltf(const std::filesystem::path& path, const rig::Clip& clip, const GltfExportOptions& options,
                 GltfFile* written = nullptr);

}  // namespace geomocap::exporters
