// A rendered sequence's 3D truth by bone role (truth.json's role_names, docs/GROUND_TRUTH.md):
// what the 3D scores (EvaluatePose3d, EvaluateTrack3d, RunRoundtrip) compare their points with.
#pragma once

#include <filesystem>
#include <span>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/eval/ground_truth.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::pipeline {

// Indices of `roles` in truth.json's role_names; DataError naming the file and the first role
// missing.
StatusOr<std::vector<int>> TruthRoleIndices(const eval::GroundTruth& truth, std::span<const rig::BoneRole> roles,
                                            const std::filesystem::path& view_dir);

}  // namespace geomocap::pipeline
