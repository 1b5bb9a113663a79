#include "geomocap/io/measures_csv.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "csv_fields.h"

namespace geomocap::io {
namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

}  // namespace

void AppendMeasuresRow(const FrameMeasures& f, std::string* out) {
  const SilhouetteMeasures& m = f.measures;
  char line[200];
  std::snprintf(line, sizeof line, "%d,%.2f,%.2f,%.1f,%.2f,%.1f,%.3f,%d\n", f.frame, static_cast<double>(m.centre_of_gravity.x),
                static_cast<double>(m.centre_of_gravity.y), static_cast<double>(m.height), static_cast<double>(m.head_limit_y),
                static_cast<double>(m.bottom_y), static_cast<double>(m.torso_angle) * kDegrees, m.torso_valid ? 1 : 0);
  *out += line;
}

StatusOr<std::vector<FrameMeasures>> ParseMeasuresCsv(const std::string& text, const std::string& name) {
  std::vector<FrameMeasures> frames;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  static constexpr const char* kFields[] = {"frame", "cog_x", "cog_y", "height", "head_limit_y", "bottom_y", "torso_angle_deg", "torso_valid"};
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (!header_seen) {
      if (line != kMeasuresCsvHeader) return DataError(where + "expected the header '" + std::string(kMeasuresCsvHeader) + "'");
      header_seen = true;
      continue;
    }
    if (line.empty()) continue;
    const auto fields = detail::SplitCommas(line);
    if (fields.size() != 8) return DataError(where + "expected 8 fields, found " + std::to_string(fields.size()));
    FrameMeasures f;
    if (!detail::ParseNumber(fields[0], &f.frame) || f.frame < 0) {
      return DataError(where + "field 'frame' is not a non-negative integer");
    }
    float v[6] = {};
    for (size_t k = 0; k < 6; ++k) {
      if (!detail::ParseNumber(fields[k + 1], &v[k]) || !std::isfinite(v[k])) {
        return DataError(where + "field '" + kFields[k + 1] + "' is not a finite number");
      }
    }
    if (!(v[2] > 0)) return DataError(where + "field 'height' must be positive");
    int valid = 0;
    if (!detail::ParseNumber(fields[7], &valid) || (valid != 0 && valid != 1)) {
      return DataError(where + "field 'torso_valid' is not 0 or 1");
    }
    if (!frames.empty() && f.frame <= frames.back().frame) {
      return DataError(where + "frame " + std::to_string(f.frame) + " comes after frame " + std::to_string(frames.back().frame) +
                       ": frames must increase");
    }
    f.measures.centre_of_gravity = ImagePoint{v[0], v[1]};
    f.measures.height = v[2];
    f.measures.head_limit_y = v[3];
    f.measures.bottom_y = v[4];
    f.measures.torso_angle = static_cast<float>(static_cast<double>(v[5]) / kDegrees);
    f.measures.torso_valid = valid == 1;
    frames.push_back(f);
  }
  if (!header_seen) return DataError(name + ": empty file, expected the header '" + std::string(kMeasuresCsvHeader) + "'");
  return frames;
}

StatusOr<std::vector<FrameMeasures>> ReadMeasuresCsv(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFoundError("cannot open measures file '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << file.rdbuf();
  if (file.bad()) return IoError("cannot read measures file '" + path.string() + "'");
  return ParseMeasuresCsv(buffer.str(), path.string());
}

}  // namespace geomocap::io
