// Bone map text -> rig::ParseBoneMapJson, then resolved against the vitruvian skeleton (a map
// naming bones the rig lacks must give an error, never an index out of range).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_rigs.h"
#include "fuzz_util.h"
#include "geomocap/rig/rig_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  auto map = rig::ParseBoneMapJson(fuzz::AsText(data, size), "fuzz-map.json");
  if (!map.ok()) return 0;
  const rig::Skeleton& skeleton = fuzz::VitruvianRig().skeleton;
  auto resolved = rig::ResolveBoneMap(*map, skeleton);
  if (!resolved.ok()) return 0;
  for (const rig::ResolvedBonePoint& p : *resolved)
    if (p.joint < 0 || static_cast<size_t>(p.joint) >= skeleton.joints.size()) std::abort();
  return 0;
}
