#include "geomocap/exporters/export_check.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace geomocap::exporters {
namespace {

std::string Number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

Status CheckClipForExport(const rig::Clip& clip, std::string_view format, double units_per_metre, StoredAs stored) {
  const std::string what = std::string(format) + " export: ";
  if (Status s = clip.Validate(); !s.ok()) return InvalidArgumentError(what + s.message());
  if (clip.poses.empty()) return InvalidArgumentError(what + "the clip has no frames");
  const double limit = stored == StoredAs::kFloat ? static_cast<double>(std::numeric_limits<float>::max()) : std::numeric_limits<double>::max();
  const char* type = stored == StoredAs::kFloat ? "a 32-bit float" : "a double";
  auto check = [&](const Eigen::Vector3d& v, const std::string& where) -> Status {
    for (int c = 0; c < 3; ++c) {
      const double stored_value = v[c] * units_per_metre;
      if (!std::isfinite(stored_value) || std::abs(stored_value) > limit) {
        return InvalidArgumentError(what + where + " " + Number(v[c]) + (units_per_metre != 1 ? " x " + Number(units_per_metre) : std::string()) +
                                    " is beyond what " + type + " holds (" + Number(limit) + ")");
      }
    }
    return Status::Ok();
  };
  const rig::Skeleton& s = clip.skeleton;
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const std::string joint = "joint '" + s.joints[j].name + "'";
    GEOMOCAP_RETURN_IF_ERROR(check(s.joints[j].rest_offset, joint + " offset"));
    if (s.joints[j].end_site) GEOMOCAP_RETURN_IF_ERROR(check(*s.joints[j].end_site, joint + " End Site"));
  }
  for (size_t f = 0; f < clip.poses.size(); ++f) {
    const rig::Pose& p = clip.poses[f];
    const std::string frame = "frame " + std::to_string(f) + ": ";
    GEOMOCAP_RETURN_IF_ERROR(check(p.root_translation, frame + "joint '" + s.joints[0].name + "' root position"));
    for (size_t j = 0; j < p.local_translations.size(); ++j) {
      GEOMOCAP_RETURN_IF_ERROR(check(p.local_translations[j], frame + "joint '" + s.joints[j].name + "' position"));
    }
  }
  return Status::Ok();
}

}  // namespace geomocap::exporters
