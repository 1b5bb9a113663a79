// Joint-limit tables: text -> rig::ApplyLimitsJson onto the vitruvian rig (rigs/limits/*.json),
// and the planar table reader ik::ParsePlanarLimits. A failed apply must leave the rig as it was.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_rigs.h"
#include "fuzz_util.h"
#include "geomocap/ik/planar_body.h"
#include "geomocap/rig/rig_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  const std::string_view text = fuzz::AsText(data, size);
  rig::RigDefinition rig = fuzz::VitruvianRig();
  const Status applied = rig::ApplyLimitsJson(text, "fuzz-limits.json", &rig);
  if (applied.ok()) {
    for (const rig::JointLimits& l : rig.limits)
      for (int a = 0; a < 3; ++a)
        if (!(l.min_deg[a] <= l.max_deg[a])) std::abort();  // the reader checks min <= max
  } else {
    for (size_t j = 0; j < rig.limits.size(); ++j)
      if (rig.limits[j].min_deg != fuzz::VitruvianRig().limits[j].min_deg || rig.limits[j].max_deg != fuzz::VitruvianRig().limits[j].max_deg)
        std::abort();  // "on error the rig is left unchanged"
  }
  (void)ik::ParsePlanarLimits(text, "fuzz-planar.json");
  return 0;
}
