// Rig JSON text -> rig::ParseRigJson; a rig that reads is validated and posed at rest.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "fuzz_util.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/rig_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  auto rig = rig::ParseRigJson(fuzz::AsText(data, size), "fuzz-rig.json");
  if (!rig.ok()) return 0;
  // The reader promises a valid skeleton with limits and stiffness parallel to its joints.
  if (!rig->skeleton.Validate().ok() || rig->limits.size() != rig->skeleton.joints.size() ||
      rig->stiffness.size() != rig->skeleton.joints.size())
    std::abort();
  std::vector<Eigen::Isometry3d> world(rig->skeleton.joints.size());
  if (!rig::ComputeWorldTransforms(rig->skeleton, rig::RestPose(rig->skeleton), world)) std::abort();
  return 0;
}
