// Retargeting between files: characters and clips read from BVH, glTF/GLB (and VRM, which is
// a GLB), FBX and Collada (through assimp), their bone maps from a file or found automatically, and the result written as
// BVH on the target skeleton or as the target avatar itself with the new animation added.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/pose.h"

namespace geomocap::pipeline {

struct CharacterFile {
  std::filesystem::path path;
  retarget::Character character;
  rig::Clip clip;  // the file's motion (a BVH's frames, a glTF's animation); one rest frame if it has none
  bool animated = false;
  std::optional<exporters::GltfClip> gltf;  // glTF files: what writing back into them needs
  std::string animation_name;  // the clip's name in the file (a glTF animation's), or empty
  bool auto_mapped = false;
  std::vector<std::string> warnings;
};

// `map`: a bone map file, or "auto" (retarget::AutoBoneMap). `animation`: which of a glTF's
// animations is the clip. Errors name the file: unknown format (.bvh, .glb, .gltf, .vrm,
// .vrma, .fbx, .dae are read), unreadable, no skeleton, a map that does not resolve.
StatusOr<CharacterFile> LoadCharacterFile(const std::filesystem::path& path, const std::string& map, int animation = 0);

struct RetargetFilesOptions {
  retarget::RetargetOptions retarget;
  bool foot_lock = false;  // pin the feet during the source's contacts (retarget::LockContacts)
  bool hand_lock = false;  // ... and the hands while the source's are held still
  retarget::FootLockOptions foot;
  // The new animation's name in a .glb; empty: the source's (its glTF animation's name, else
  // its file's stem: "cmu_02_01").
  std::string animation_name;
  // A .glb's other animations: kept after the new one, which comes first, or dropped.
  exporters::ExistingClips existing_clips = exporters::ExistingClips::kKeep;
};

// The name WriteRetargeted gives the new animation for `options` and `source`.
std::string RetargetedAnimationName(const CharacterFile& source, const RetargetFilesOptions& options);

// source's clip on target, written to `out`: ".bvh" the target skeleton as BVH (its own
// names and axes), ".glb" the target avatar (a glTF target only) with the clip added as its
// first animation (or its only one).
// DataError naming the source when it has no animation.
Status WriteRetargeted(const CharacterFile& source, const CharacterFile& target, const std::filesystem::path& out,
                       const RetargetFilesOptions& options, rig::Clip* result = nullptr);

}  // namespace geomocap::pipeline
