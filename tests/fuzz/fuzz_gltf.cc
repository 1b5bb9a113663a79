// glTF / GLB bytes -> exporters::ReadGltfClip, as `geomocap retarget --target` reads an
// avatar: a file that reads gets an automatic bone map and, when one is found, the vitruvian
// rest pose retargeted onto it. Inputs starting with the GLB magic are written as .glb, others
// as .gltf (JSON, whose buffers must be embedded: a fuzzed URI names no file here).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fuzz_util.h"
#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/kinematics.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  static fuzz::ScratchFile glb(".glb");
  static fuzz::ScratchFile gltf(".gltf");
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  fuzz::ScratchFile& file = binary ? glb : gltf;
  if (!file.Write(data, size)) return 0;
  auto read = exporters::ReadGltfClip(file.path());
  if (!read.ok()) return 0;
  const rig::Clip& clip = read->clip;
  if (!clip.skeleton.Validate().ok()) std::abort();  // the reader promises a valid skeleton
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  for (const rig::Pose& pose : clip.poses)
    if (!rig::ComputeWorldTransforms(clip.skeleton, pose, world)) std::abort();
  auto map = retarget::AutoBoneMap(clip.skeleton);
  if (!map.ok()) return 0;
  auto character = retarget::MakeCharacter(clip.skeleton, read->rest, *map);
  if (!character.ok()) return 0;
  if (!clip.poses.empty()) (void)retarget::RetargetClip(clip, *character, *character);
  return 0;
}
