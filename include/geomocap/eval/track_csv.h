// Reader for the labelled track that the labellers write (DESIGN.md "Track file"):
//   frame,label,x,y,intensity[,...]
// one row per labelled point per frame; frames with no labelled point have no row.
//
// Columns are found by name so that later writers may add columns (state, reliability, ...)
// without breaking evaluation: frame, label, x and y are required, every other column is
// ignored. Rows labelled `noise` (the sixth class, thesis 3.1) are counted and skipped: the
// metric only scores the five extremities.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/eval/ground_truth.h"

namespace geomocap::eval {

// The labelled points of one frame; a label without a row is absent.
struct TrackFrame {
  int frame = -1;                                 // 0-based input index
  std::array<bool, kNumLabels> present{};         // label k has a row in this frame
  std::array<ImagePoint, kNumLabels> position{};  // image pixels; meaningful when present[k]
};

struct Track {
  std::string source;              // the file (or name) it was read from, for messages
  std::vector<TrackFrame> frames;  // increasing `frame`, only frames with at least one label row
  int noise_rows = 0;              // rows labelled `noise`, skipped
  std::vector<std::string> warnings;  // oddities that did not stop reading (ignored columns, noise rows)
};

// Strict reader. The header must name frame, label, x and y (each once; surrounding spaces are
// trimmed); every row must have as many fields as the header; frame a non-negative integer;
// x, y finite numbers; label one of kLabelNames or `noise`; at most one row per label per
// frame. Rows may come in any frame order. Errors name `name`, the line and the field
// ("track.csv:7: field 'label': unknown label 'hand'").
StatusOr<Track> ParseTrackCsv(const std::string& text, const std::string& name);

// Reads `path` (its path names it in messages).
StatusOr<Track> ReadTrackCsv(const std::filesystem::path& path);

}  // namespace geomocap::eval
