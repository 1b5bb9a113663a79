// The vitruvian rig of rigs/, read once: what the bone-map and limits targets apply their
// inputs to.
#pragma once

#include <cstdlib>
#include <string>

#include "geomocap/rig/rig_json.h"

namespace geomocap::fuzz {

inline const rig::RigDefinition& VitruvianRig() {
  static const rig::RigDefinition rig = [] {
    auto r = rig::LoadRigJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/vitruvian.json");
    if (!r.ok()) std::abort();  // the source tree is broken: nothing to fuzz against
    return *r;
  }();
  return rig;
}

}  // namespace geomocap::fuzz
