// The silhouette measures beside a candidate dump: one CSV row per frame with a silhouette,
//   frame,cog_x,cog_y,height,head_limit_y,bottom_y,torso_angle_deg,torso_valid
// (pixels, image coordinates; the torso angle in degrees modulo 180; torso_valid 0 or 1), so
// that `geomocap track --candidates` builds the same prior maps as from masks. Frames absent from
// the file had no silhouette. No OpenCV here.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"

namespace geomocap::io {

inline constexpr char kMeasuresCsvHeader[] =
    "frame,cog_x,cog_y,height,head_limit_y,bottom_y,torso_angle_deg,torso_valid";

struct FrameMeasures {
  int frame = -1;
  SilhouetteMeasures measures;
};

// Appends one frame's row (no header) to `out`.
void AppendMeasuresRow(const FrameMeasures& frame, std::string* out);

// Strict reader: the exact header, eight fields per row, finite numbers, a positive height,
// torso_valid 0 or 1, frames strictly increasing. Errors name the file, the line and the field.
StatusOr<std::vector<FrameMeasures>> ReadMeasuresCsv(const std::filesystem::path& path);
StatusOr<std::vector<FrameMeasures>> ParseMeasuresCsv(const std::string& text, const std::string& name);

}  // namespace geomocap::io
