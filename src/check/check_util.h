// Private to the check target: what the checks, the validator run and the report formatting share.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "geomocap/check/clip_check.h"

namespace geomocap::check {

inline std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

inline void AddIssue(ClipCheckReport* r, IssueSeverity severity, std::string code, std::string message, int frame = -1) {
  r->issues.push_back({severity, std::move(code), std::move(message), frame});
}

// "+Y" for an axis within 0.999 of one, else its three components.
inline std::string AxisName(const Eigen::Vector3d& a) {
  Eigen::Index i = 0;
  a.cwiseAbs().maxCoeff(&i);
  if (std::abs(a[i]) > 0.999) return std::string(a[i] > 0 ? "+" : "-") + "XYZ"[i];
  return "(" + Fixed(a.x(), 3) + ", " + Fixed(a.y(), 3) + ", " + Fixed(a.z(), 3) + ")";
}

// The Khronos glTF-Validator on `path` when options.node and options.validator_module are
// there: its figures in report->validator, its errors and warnings as issues.
void RunValidator(const std::filesystem::path& path, const ClipCheckOptions& options, ClipCheckReport* report);

}  // namespace geomocap::check
