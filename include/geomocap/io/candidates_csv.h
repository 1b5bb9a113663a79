// The candidate dump: one CSV row per crucial-point candidate per frame (DESIGN.md),
//   frame,index,x,y,intensity,contour_index
// frame is the 0-based input index, index the candidate's rank within its frame (contour
// order), x/y image pixels, intensity geodesic pixels. Frames without candidates have no row.
// No OpenCV here: the labellers read this file without linking any image library.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"

namespace geomocap::io {

inline constexpr char kCandidatesCsvHeader[] = "frame,index,x,y,intensity,contour_index";

// Appends the rows of one frame (no header) to `out`.
void AppendCandidateRows(const FrameCandidates& frame, std::string* out);

// Strict reader: the exact header, six fields per row, integer frame/index/contour_index,
// finite numbers, frames non-decreasing, indices 0, 1, ... within a frame. Errors name the
// file, the line and the field. Frames absent from the file are absent from the result.
StatusOr<std::vector<FrameCandidates>> ReadCandidatesCsv(const std::filesystem::path& path);

// The same, from text already in memory (`name` is used in messages).
StatusOr<std::vector<FrameCandidates>> ParseCandidatesCsv(const std::string& text, const std::string& name);

}  // namespace geomocap::io
