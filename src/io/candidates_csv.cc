#include "geomocap/io/candidates_csv.h"

#include "csv_fields.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string_view>

namespace geomocap::io {
namespace {

void AppendNumber(float v, std::string* out) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.2f", static_cast<double>(v));
  out->append(buf, static_cast<size_t>(n));
}

using detail::ParseNumber;
using detail::SplitCommas;

}  // namespace

void AppendCandidateRows(const FrameCandidates& frame, std::string* out) {
  for (size_t i = 0; i < frame.candidates.size(); ++i) {
    const Candidate& c = frame.candidates[i];
    out->append(std::to_string(frame.frame));
    out->push_back(',');
    out->append(std::to_string(i));
    out->push_back(',');
    AppendNumber(c.position.x, out);
    out->push_back(',');
    AppendNumber(c.position.y, out);
    out->push_back(',');
    AppendNumber(c.intensity, out);
    out->push_back(',');
    out->append(std::to_string(c.contour_index));
    out->push_back('\n');
  }
}

StatusOr<std::vector<FrameCandidates>> ParseCandidatesCsv(const std::string& text, const std::string& name) {
  std::vector<FrameCandidates> frames;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  static constexpr const char* kFields[] = {"frame", "index", "x", "y", "intensity", "contour_index"};
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (!header_seen) {
      if (line != kCandidatesCsvHeader) {
        return DataError(where + "expected the header '" + std::string(kCandidatesCsvHeader) + "'");
      }
      header_seen = true;
      continue;
    }
    if (line.empty()) continue;
    const auto fields = SplitCommas(line);
    if (fields.size() != 6) {
      return DataError(where + "expected 6 fields, found " + std::to_string(fields.size()));
    }
    int frame = 0, index = 0, contour_index = 0;
    float x = 0, y = 0, intensity = 0;
    if (!ParseNumber(fields[0], &frame) || frame < 0) return DataError(where + "field 'frame' is not a non-negative integer");
    if (!ParseNumber(fields[1], &index) || index < 0) return DataError(where + "field 'index' is not a non-negative integer");
    float* floats[] = {&x, &y, &intensity};
    for (int k = 0; k < 3; ++k) {
      if (!ParseNumber(fields[static_cast<size_t>(2 + k)], floats[k]) || !std::isfinite(*floats[k])) {
        return DataError(where + "field '" + kFields[2 + k] + "' is not a finite number");
      }
    }
    if (!ParseNumber(fields[5], &contour_index) || contour_index < 0) {
      return DataError(where + "field 'contour_index' is not a non-negative integer");
    }
    if (!frames.empty() && frame < frames.back().frame) {
      return DataError(where + "frame " + std::to_string(frame) + " comes after frame " +
                       std::to_string(frames.back().frame) + ": frames must not decrease");
    }
    if (frames.empty() || frames.back().frame != frame) {
      frames.emplace_back();
      frames.back().frame = frame;
    }
    FrameCandidates& fc = frames.back();
    if (static_cast<size_t>(index) != fc.candidates.size()) {
      return DataError(where + "field 'index' is " + std::to_string(index) + ", expected " +
                       std::to_string(fc.candidates.size()));
    }
    fc.candidates.push_back(Candidate{ImagePoint{x, y}, intensity, contour_index});
  }
  if (!header_seen) return DataError(name + ": empty file, expected the header '" + std::string(kCandidatesCsvHeader) + "'");
  return frames;
}

StatusOr<std::vector<FrameCandidates>> ReadCandidatesCsv(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFoundError("cannot open candidates file '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << file.rdbuf();
  if (file.bad()) return IoError("cannot read candidates file '" + path.string() + "'");
  return ParseCandidatesCsv(buffer.str(), path.string());
}

}  // namespace geomocap::io
