#include "geomocap/exporters/confidence_csv.h"

#include "geomocap/core/atomic_file.h"
#include "geomocap/exporters/number_format.h"

namespace geomocap::exporters {

StatusOr<std::string> FormatConfidenceCsv(const rig::Clip& clip, const std::vector<std::string>& names) {
  if (Status s = clip.Validate(); !s.ok()) return InvalidArgumentError("confidence CSV: " + s.message());
  if (clip.confidence.empty()) return InvalidArgumentError("confidence CSV: the clip carries no confidence");
  const int n = clip.skeleton.num_joints();
  if (static_cast<int>(names.size()) != n) {
    return InvalidArgumentError("confidence CSV: " + std::to_string(names.size()) + " names for " + std::to_string(n) + " joints");
  }
  std::string out = "frame,time_s";
  for (const std::string& name : names) out += "," + name;
  out += '\n';
  auto number = [&](double v, int decimals) { AppendFixed(v, decimals, &out); };
  for (int f = 0; f < clip.num_frames(); ++f) {
    out += std::to_string(f) + ",";
    number(f * clip.frame_time_s, 6);
    for (int j = 0; j < n; ++j) {
      out += ',';
      number(static_cast<double>(clip.confidence_at(f, j)), 3);
    }
    out += '\n';
  }
  return out;
}

Status WriteConfidenceCsv(const std::filesystem::path& path, const rig::Clip& clip, const std::vector<std::string>& names) {
  GEOMOCAP_ASSIGN_OR_RETURN(const std::string text, FormatConfidenceCsv(clip, names));
  return WriteFileAtomically(path, text).WithContext("confidence CSV: ");
}

}  // namespace geomocap::exporters
