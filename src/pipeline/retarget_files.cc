#include "geomocap/pipeline/retarget_files.h"

#include <cctype>

#include "geomocap/exporters/assimp_reader.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::pipeline {
namespace {

std::string Extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

StatusOr<CharacterFile> LoadCharacterFile(const std::filesystem::path& path, const std::string& map, int animation) {
  CharacterFile out;
  out.path = path;
  const std::string ext = Extension(path);
  rig::Pose rest;
  if (ext == ".bvh") {
    GEOMOCAP_ASSIGN_OR_RETURN(rig::BvhClip bvh, rig::ReadBvh(path));
    out.clip = std::move(bvh.clip);
    out.animated = out.clip.num_frames() > 0;
    out.warnings = std::move(bvh.warnings);
    rest = rig::RestPose(out.clip.skeleton);
  } else if (ext == ".glb" || ext == ".gltf" || ext == ".vrm" || ext == ".vrma") {
    GEOMOCAP_ASSIGN_OR_RETURN(exporters::GltfClip g, exporters::ReadGltfClip(path, {.animation = animation}));
    out.clip = g.clip;
    rest = g.rest;
    out.warnings = g.warnings;
    out.gltf = std::move(g);
    out.animated = out.gltf->clip.num_frames() > 1;
  } else if (ext == ".fbx" || ext == ".dae") {
    GEOMOCAP_ASSIGN_OR_RETURN(exporters::AssimpClip a, exporters::ReadAssimpClip(path, animation));
    out.clip = std::move(a.clip);
    rest = std::move(a.rest);
    out.animated = a.animated;
    out.warnings = std::move(a.warnings);
  } else {
    return UnsupportedError(path.string() + ": unknown format '" + ext + "' (read: .bvh, .glb, .gltf, .vrm, .vrma, .fbx, .dae)");
  }
  rig::BoneMap bone_map;
  if (map.empty() || map == "auto") {
    auto found = retarget::AutoBoneMap(out.clip.skeleton);
    if (!found.ok()) return Status(found.status().code(), path.string() + ": " + found.status().message());
    bone_map = std::move(*found);
    out.auto_mapped = true;
  } else {
    GEOMOCAP_ASSIGN_OR_RETURN(bone_map, rig::LoadBoneMapJson(map));
  }
  auto character = retarget::MakeCharacter(out.clip.skeleton, rest, bone_map);
  if (!character.ok()) return Status(character.status().code(), path.string() + ": " + character.status().message());
  out.character = std::move(*character);
  return out;
}

Status WriteRetargeted(const CharacterFile& source, const CharacterFile& target, const std::filesystem::path& out,
                       const RetargetFilesOptions& options, rig::Clip* result) {
  if (!source.animated) return DataError(source.path.string() + ": no animation to retarget");
  GEOMOCAP_ASSIGN_OR_RETURN(rig::Clip clip, retarget::RetargetClip(source.clip, source.character, target.character, options.retarget));
  if (options.foot_lock) retarget::LockFeet(retarget::DetectFootContacts(source.clip, source.character, options.foot), target.character, options.foot, &clip);
  const std::string ext = Extension(out);
  if (ext == ".bvh") {
    exporters::BvhExportOptions o;
    o.names = exporters::BoneNames::kRig;
    o.order = target.character.skeleton.joints[0].rotation_order;
    GEOMOCAP_RETURN_IF_ERROR(exporters::WriteBvh(out, clip, o));
  } else if (ext == ".glb") {
    if (!target.gltf) return InvalidArgumentError(out.string() + ": a .glb output needs a glTF target (the avatar it adds the animation to)");
    GEOMOCAP_RETURN_IF_ERROR(exporters::WriteGltfWithAnimation(target.path, *target.gltf, clip, options.animation_name, out));
  } else {
    return InvalidArgumentError(out.string() + ": the output must end in .bvh or .glb");
  }
  if (result != nullptr) *result = std::move(clip);
  return Status::Ok();
}

}  // namespace geomocap::pipeline
