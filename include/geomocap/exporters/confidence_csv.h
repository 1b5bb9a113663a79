// The clip's per-joint confidence as a CSV sidecar (for BVH, which has nowhere to keep it,
// and for cleanup tools that read tables): "frame,time_s,<joint>,<joint>,...", one row a
// frame, values in [0, 1] (rig::Clip::confidence), joints named as the exporters name them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"

namespace geomocap::exporters {

// The CSV's text; InvalidArgument for a clip without confidence or with `names` not one a joint.
StatusOr<std::string> FormatConfidenceCsv(const rig::Clip& clip, const std::vector<std::string>& names);

// Written atomically: on any error nothing is left at `path`.
Status WriteConfidenceCsv(const std::filesystem::path& path, const rig::Clip& clip, const std::vector<std::string>& names);

}  // namespace geomocap::exporters
