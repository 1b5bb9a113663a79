// The capture report's JSON pieces, shared by FormatCaptureReportJson (the whole report as one
// nlohmann tree) and StreamCaptureReportJson (the same bytes, one frame at a time): the header
// fields before "per_frame", and one frame's entry. tests/pipeline/capture_stream_test.cc
// checks the two reports byte for byte.
#pragma once

#include <array>
#include <cmath>

#include <nlohmann/json.hpp>

#include "geomocap/pipeline/capture.h"

namespace geomocap::pipeline::report_json {

inline constexpr std::array<const char*, fusion::kNumLabels> kLabels = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};

// `v` to 1 / `per` (a measure's -1, "not measured", kept as is).
inline double Rounded(double v, double per) { return v < 0 ? v : std::round(v * per) / per; }

// Everything before "per_frame".
inline nlohmann::ordered_json Header(const CaptureSummary& s) {
  nlohmann::ordered_json j;
  j["version"] = 1;
  j["input"] = s.input;
  if (!s.side_input.empty()) j["side_input"] = s.side_input;
  j["views"] = s.side_input.empty() ? 1 : 2;
  j["fps"] = s.fps;
  j["frames"] = s.frames.size();
  nlohmann::ordered_json summary;
  summary["silhouette_lost_frames"] = s.lost_frames();
  summary["merged_frames"] = s.merged_frames();
  summary["inferred_frames"] = s.inferred_frames();
  const auto by_label = s.inferred_by_label();
  for (size_t k = 0; k < kLabels.size(); ++k) summary["inferred_by_label"][kLabels[k]] = by_label[k];
  // The fit against the images (no truth needed).
  summary["poor_fit_frames"] = s.poor_fit_frames();
  summary["silhouette_iou_median"] = Rounded(s.median_silhouette_iou(0), 1000);
  if (!s.side_input.empty()) summary["side_silhouette_iou_median"] = Rounded(s.median_silhouette_iou(1), 1000);
  summary["label_distance_median_pct"] = s.median_label_distance() < 0 ? -1.0 : Rounded(100 * s.median_label_distance(), 100);
  j["summary"] = summary;
  const CleanupReport& c = s.cleanup;
  j["cleanup"] = {{"ground_shift_m", c.ground_shift_m},
                  {"foot_contacts", c.contacts},
                  {"foot_locked", c.foot_locked},
                  {"slide_per_contact_before_m", c.slide_before_m},
                  {"slide_per_contact_after_m", c.slide_after_m},
                  {"lock_frames_clamped_to_limits", c.lock_frames_clamped},
                  {"jitter_before_deg", c.jitter_before_deg},
                  {"jitter_after_deg", c.jitter_after_deg}};
  j["warnings"] = s.warnings;
  if (!s.outputs.empty()) {
    nlohmann::ordered_json outputs = nlohmann::ordered_json::array();
    for (const CaptureOutput& o : s.outputs) {
      outputs.push_back({{"path", o.path}, {"format", o.format}, {"up", o.up}, {"forward", o.forward}, {"unit", o.unit}, {"target", o.target}});
    }
    j["outputs"] = outputs;
  }
  return j;
}

// One frame's entry of "per_frame".
inline nlohmann::ordered_json Frame(const CaptureFrameQuality& q) {
  nlohmann::ordered_json f;
  f["frame"] = q.frame;
  nlohmann::ordered_json flags = nlohmann::ordered_json::array();
  if (q.front_lost) flags.push_back("front_silhouette_lost");
  if (q.side_lost) flags.push_back("side_silhouette_lost");
  if (q.merged) flags.push_back("silhouette_merged");
  if (q.cut_by_border) flags.push_back("cut_by_border");
  if (q.inferred()) flags.push_back("extremity_inferred");
  if (q.poor_fit) flags.push_back("poor_fit");
  f["flags"] = flags;
  for (size_t k = 0; k < kLabels.size(); ++k) f["points"][kLabels[k]] = PointOriginName(q.origin[k]);
  f["residual_cm"] = std::round(q.residual_m * 1000) / 10;
  f["silhouette_iou"] = Rounded(q.silhouette_iou[0], 1000);
  if (q.silhouette_iou[1] >= 0) f["side_silhouette_iou"] = Rounded(q.silhouette_iou[1], 1000);
  f["label_distance_pct"] = q.label_distance < 0 ? -1.0 : Rounded(100 * q.label_distance, 100);
  nlohmann::ordered_json contacts = nlohmann::ordered_json::array();
  if (q.foot_contact[0]) contacts.push_back("left_foot");
  if (q.foot_contact[1]) contacts.push_back("right_foot");
  f["foot_contacts"] = contacts;
  return f;
}

}  // namespace geomocap::pipeline::report_json
