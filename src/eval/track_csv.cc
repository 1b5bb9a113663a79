#include "geomocap/eval/track_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

namespace geomocap::eval {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> SplitCommas(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

template <typename T>
bool ParseNumber(std::string_view s, T* value) {
  if (s.empty()) return false;
  const auto result = std::from_chars(s.data(), s.data() + s.size(), *value);
  return result.ec == std::errc() && result.ptr == s.data() + s.size();
}

// Where the first row of a label in a frame was, for duplicate messages.
struct Slot {
  TrackFrame frame;
  std::array<int, kNumLabels> line{};
};

}  // namespace

StatusOr<Track> ParseTrackCsv(const std::string& text, const std::string& name) {
  static constexpr const char* kRequired[] = {"frame", "label", "x", "y"};
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  size_t num_fields = 0;
  size_t column[4] = {0, 0, 0, 0};  // index of frame, label, x, y
  std::map<int, Slot> frames;
  Track track;
  track.source = name;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (!header_seen) {
      if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 byte-order mark
      if (Trim(line).empty()) continue;  // leading blank lines
      const auto names = SplitCommas(line);
      num_fields = names.size();
      std::vector<std::string> ignored;
      for (size_t i = 0; i < names.size(); ++i) {
        if (names[i].empty()) return DataError(where + "header column " + std::to_string(i + 1) + " has no name");
        for (size_t j = 0; j < i; ++j) {
          if (names[j] == names[i]) return DataError(where + "header names column '" + std::string(names[i]) + "' twice");
        }
      }
      for (size_t r = 0; r < 4; ++r) {
        const auto it = std::find(names.begin(), names.end(), std::string_view(kRequired[r]));
        if (it == names.end()) {
          return DataError(where + "header lacks the column '" + kRequired[r] +
                           "' (expected at least frame,label,x,y)");
        }
        column[r] = static_cast<size_t>(it - names.begin());
      }
      for (const auto& n : names) {
        if (n != "frame" && n != "label" && n != "x" && n != "y" && n != "intensity") ignored.emplace_back(n);
      }
      if (!ignored.empty()) {
        std::string list;
        for (const auto& n : ignored) list += (list.empty() ? "" : ", ") + n;
        track.warnings.push_back(name + ": columns not used by the evaluation: " + list);
      }
      header_seen = true;
      continue;
    }
    if (Trim(line).empty()) continue;
    const auto fields = SplitCommas(line);
    if (fields.size() != num_fields) {
      return DataError(where + "expected " + std::to_string(num_fields) + " fields (as in the header), found " +
                       std::to_string(fields.size()));
    }
    int frame = 0;
    if (!ParseNumber(fields[column[0]], &frame) || frame < 0) {
      return DataError(where + "field 'frame': '" + std::string(fields[column[0]]) + "' is not a non-negative integer");
    }
    const std::string_view label = fields[column[1]];
    if (label == "noise") {
      ++track.noise_rows;
      continue;
    }
    const int k = LabelIndex(label);
    if (k < 0) {
      return DataError(where + "field 'label': unknown label '" + std::string(label) +
                       "' (expected head, left_hand, right_hand, left_foot, right_foot or noise)");
    }
    float xy[2] = {0, 0};
    for (int c = 0; c < 2; ++c) {
      const std::string_view f = fields[column[2 + c]];
      if (!ParseNumber(f, &xy[c]) || !std::isfinite(xy[c])) {
        return DataError(where + "field '" + kRequired[2 + c] + "': '" + std::string(f) + "' is not a finite number");
      }
    }
    Slot& slot = frames[frame];
    slot.frame.frame = frame;
    const auto ku = static_cast<size_t>(k);
    if (slot.frame.present[ku]) {
      return DataError(where + "frame " + std::to_string(frame) + " has a second '" + std::string(label) +
                       "' row (the first is on line " + std::to_string(slot.line[ku]) + ")");
    }
    slot.frame.present[ku] = true;
    slot.frame.position[ku] = ImagePoint{xy[0], xy[1]};
    slot.line[ku] = line_no;
  }
  if (!header_seen) return DataError(name + ": empty file, expected a header with frame,label,x,y");
  track.frames.reserve(frames.size());
  for (const auto& [frame, slot] : frames) track.frames.push_back(slot.frame);
  if (track.noise_rows > 0) {
    track.warnings.push_back(name + ": " + std::to_string(track.noise_rows) + " rows labelled 'noise' were skipped");
  }
  return track;
}

StatusOr<Track> ReadTrackCsv(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFoundError("cannot open track file '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << file.rdbuf();
  if (file.bad()) return IoError("cannot read track file '" + path.string() + "'");
  return ParseTrackCsv(buffer.str(), path.string());
}

}  // namespace geomocap::eval
