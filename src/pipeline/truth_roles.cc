#include "geomocap/pipeline/truth_roles.h"

#include <algorithm>

namespace geomocap::pipeline {

StatusOr<std::vector<int>> TruthRoleIndices(const eval::GroundTruth& truth, std::span<const rig::BoneRole> roles,
                                            const std::filesystem::path& view_dir) {
  std::vector<int> index;
  for (const rig::BoneRole role : roles) {
    const auto it = std::find(truth.role_names.begin(), truth.role_names.end(), rig::BoneRoleName(role));
    if (it == truth.role_names.end()) {
      return DataError("'" + (view_dir / "truth.json").string() + "': role_names lacks '" + rig::BoneRoleName(role) +
                       "' (a sequence rendered before roles_3d existed: render it again)");
    }
    index.push_back(static_cast<int>(it - truth.role_names.begin()));
  }
  return index;
}

}  // namespace geomocap::pipeline
