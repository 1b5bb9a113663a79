// The capture's report: every frame's quality flags as JSON, and a summary for the terminal.
#include <algorithm>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "geomocap/pipeline/capture.h"
#include "capture_report_json.h"

namespace geomocap::pipeline {
namespace {

// "12, 13, 40 and 7 more": the first frames of a kind, for the user to look at.
template <typename Pred>
std::string FirstFrames(const CaptureSummary& s, Pred pred, int shown = 5) {
  std::string out;
  long n = 0;
  for (const CaptureFrameQuality& q : s.frames) {
    if (!pred(q)) continue;
    if (n < shown) out += (n == 0 ? "" : ", ") + std::to_string(q.frame);
    ++n;
  }
  if (n > shown) out += " and " + std::to_string(n - shown) + " more";
  return out;
}

}  // namespace

std::string FormatCaptureReportJson(const CaptureSummary& s) {
  nlohmann::ordered_json j = report_json::Header(s);
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (const CaptureFrameQuality& q : s.frames) frames.push_back(report_json::Frame(q));
  j["per_frame"] = frames;
  return j.dump(1) + "\n";
}

std::string FormatCaptureSummary(const CaptureSummary& s) {
  char line[512];
  std::string out;
  std::snprintf(line, sizeof line, "capture: %zu frames (%s): silhouette lost in %ld, merged in %ld; an extremity inferred in %ld\n",
                s.frames.size(), s.side_input.empty() ? "one camera" : "two views", s.lost_frames(), s.merged_frames(), s.inferred_frames());
  out += line;
  if (s.lost_frames() > 0) out += "capture:   silhouette lost in frames " + FirstFrames(s, [](const auto& q) { return q.lost(); }) + "\n";
  if (s.merged_frames() > 0) out += "capture:   silhouette merged in frames " + FirstFrames(s, [](const auto& q) { return q.merged; }) + "\n";
  if (s.inferred_frames() > 0) {
    const auto by_label = s.inferred_by_label();
    std::string parts;
    for (size_t k = 0; k < report_json::kLabels.size(); ++k) {
      if (by_label[k] > 0) parts += (parts.empty() ? "" : ", ") + std::string(report_json::kLabels[k]) + " " + std::to_string(by_label[k]);
    }
    out += "capture:   not seen (held or guessed): " + parts + " frames; first " +
           FirstFrames(s, [](const auto& q) { return q.inferred(); }) + "\n";
  }
  if (s.median_silhouette_iou(0) >= 0) {
    char side[32] = "";
    if (!s.side_input.empty()) std::snprintf(side, sizeof side, " (side %.2f)", s.median_silhouette_iou(1));
    std::snprintf(line, sizeof line,
                  "capture: fit against the images: silhouette IoU median %.2f%s, labels %.1f %% of the height from the body; poor fit in %ld frames\n",
                  s.median_silhouette_iou(0), side, 100 * std::max(0.0, s.median_label_distance()), s.poor_fit_frames());
    out += line;
    if (s.poor_fit_frames() > 0) out += "capture:   poor fit in frames " + FirstFrames(s, [](const auto& q) { return q.poor_fit; }) + "\n";
  }
  const CleanupReport& c = s.cleanup;
  std::snprintf(line, sizeof line,
                "capture: ground moved by %+.1f cm; %d foot contacts, slide per contact %.1f cm -> %.1f cm (%s); jitter %.2f -> %.2f deg\n",
                100 * c.ground_shift_m, c.contacts, 100 * c.slide_before_m, 100 * c.slide_after_m,
                c.foot_locked ? "locked" : "not locked", c.jitter_before_deg, c.jitter_after_deg);
  out += line;
  if (c.lock_frames_clamped > 0) {
    out += "capture:   in " + std::to_string(c.lock_frames_clamped) + " frames the lock went past a joint limit and was held at it\n";
  }
  for (const std::string& w : s.warnings) out += "capture: warning: " + w + "\n";
  return out;
}

}  // namespace geomocap::pipeline
