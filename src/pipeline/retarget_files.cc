#include "geomocap/pipeline/retarget_files.h"

#include <cctype>
#include <optional>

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

// A VRM humanoid's own bone map: VRM names the bones, so nothing is guessed. Roles VRM leaves
// optional (upperChest, the toes, the fingers) fall back to the next bone up; the head top is
// the head (VRM has no head-top bone): a bone of no length, turned without rest alignment.
std::optional<rig::BoneMap> VrmBoneMap(const rig::Skeleton& skeleton, const std::vector<std::pair<std::string, int>>& humanoid) {
  auto joint = [&](const std::vector<const char*>& names) -> std::optional<rig::BonePoint> {
    for (const char* name : names) {
      for (const auto& [bone, j] : humanoid) {
        if (bone == name) return rig::BonePoint{skeleton.joints[static_cast<size_t>(j)].name, false};
      }
    }
    return std::nullopt;
  };
  using R = rig::BoneRole;
  // Vectors, not initializer_lists: a list's array would not outlive the pair it is copied into.
  const std::pair<R, std::vector<const char*>> roles[] = {
      {R::kHips, {"hips"}}, {R::kSpine, {"spine"}}, {R::kChest, {"upperChest", "chest", "spine"}}, {R::kNeck, {"neck"}},
      {R::kHead, {"head"}}, {R::kHeadTop, {"head"}},
      {R::kLeftShoulder, {"leftUpperArm"}}, {R::kLeftElbow, {"leftLowerArm"}}, {R::kLeftWrist, {"leftHand"}},
      {R::kLeftHandTip, {"leftMiddleDistal", "leftMiddleIntermediate", "leftMiddleProximal", "leftHand"}},
      {R::kRightShoulder, {"rightUpperArm"}}, {R::kRightElbow, {"rightLowerArm"}}, {R::kRightWrist, {"rightHand"}},
      {R::kRightHandTip, {"rightMiddleDistal", "rightMiddleIntermediate", "rightMiddleProximal", "rightHand"}},
      {R::kLeftHip, {"leftUpperLeg"}}, {R::kLeftKnee, {"leftLowerLeg"}}, {R::kLeftAnkle, {"leftFoot"}}, {R::kLeftToe, {"leftToes", "leftFoot"}},
      {R::kRightHip, {"rightUpperLeg"}}, {R::kRightKnee, {"rightLowerLeg"}}, {R::kRightAnkle, {"rightFoot"}}, {R::kRightToe, {"rightToes", "rightFoot"}},
  };
  rig::BoneMap map;
  map.name = "vrm";
  for (const auto& [role, names] : roles) {
    const std::optional<rig::BonePoint> p = joint(names);
    if (!p) return std::nullopt;
    map.roles[static_cast<size_t>(role)] = {*p};
  }
  return map;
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
    out.animation_name = g.animation_name;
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
  // IK helper feet (RobotExpressive's): the shins get their ends, the feet ride on them.
  const std::vector<retarget::Follower> followers = retarget::AttachIkFeet(&out.clip.skeleton, rest);
  for (const retarget::Follower& f : followers) {
    out.warnings.push_back(out.clip.skeleton.joints[static_cast<size_t>(f.joint)].name + " is outside its leg's chain (an IK target): it rides on " +
                           out.clip.skeleton.joints[static_cast<size_t>(f.follows)].name + ", whose end it marks");
  }
  rig::BoneMap bone_map;
  std::optional<rig::BoneMap> vrm;
  if ((map.empty() || map == "auto") && out.gltf && !out.gltf->humanoid.empty()) vrm = VrmBoneMap(out.clip.skeleton, out.gltf->humanoid);
  if (vrm) {
    bone_map = std::move(*vrm);
    out.auto_mapped = true;
  } else if (map.empty() || map == "auto") {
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
  out.character.followers = followers;
  return out;
}

std::string RetargetedAnimationName(const CharacterFile& source, const RetargetFilesOptions& options) {
  if (!options.animation_name.empty()) return options.animation_name;
  if (!source.animation_name.empty()) return source.animation_name;
  const std::string stem = source.path.stem().string();
  return stem.empty() ? "retargeted" : stem;
}

Status WriteRetargeted(const CharacterFile& source, const CharacterFile& target, const std::filesystem::path& out,
                       const RetargetFilesOptions& options, rig::Clip* result) {
  if (!source.animated) return DataError(source.path.string() + ": no animation to retarget");
  GEOMOCAP_ASSIGN_OR_RETURN(rig::Clip clip, retarget::RetargetClip(source.clip, source.character, target.character, options.retarget));
  std::vector<retarget::Contact> contacts;
  if (options.foot_lock) contacts = retarget::DetectFootContacts(source.clip, source.character, options.foot);
  if (options.hand_lock) {
    const std::vector<retarget::Contact> hands = retarget::DetectHandContacts(source.clip, source.character, options.foot);
    contacts.insert(contacts.end(), hands.begin(), hands.end());
  }
  retarget::LockContacts(contacts, target.character, options.foot, &clip);
  const std::string ext = Extension(out);
  if (ext == ".bvh") {
    exporters::BvhExportOptions o;
    o.names = exporters::BoneNames::kRig;
    o.order = target.character.skeleton.joints[0].rotation_order;
    GEOMOCAP_RETURN_IF_ERROR(exporters::WriteBvh(out, clip, o));
  } else if (ext == ".glb") {
    if (!target.gltf) return InvalidArgumentError(out.string() + ": a .glb output needs a glTF target (the avatar it adds the animation to)");
    GEOMOCAP_RETURN_IF_ERROR(
        exporters::WriteGltfWithAnimation(target.path, *target.gltf, clip, RetargetedAnimationName(source, options), out, options.existing_clips));
  } else {
    return InvalidArgumentError(out.string() + ": the output must end in .bvh or .glb");
  }
  if (result != nullptr) *result = std::move(clip);
  return Status::Ok();
}

}  // namespace geomocap::pipeline
