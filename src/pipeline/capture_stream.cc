// The capture's long-input side: the clip grown pose by pose, and the report written frame by
// frame (docs/PERFORMANCE.md, "Long inputs").
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "geomocap/pipeline/capture.h"

namespace geomocap::pipeline {
namespace {

// As capture_report.cc's: StreamCaptureReportJson writes FormatCaptureReportJson's report
// (tests/pipeline/spool_test.cc checks the two byte for byte).
constexpr std::array<const char*, fusion::kNumLabels> kLabels = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};

// One frame's entry of the report's "per_frame", as FormatCaptureReportJson builds it.
nlohmann::ordered_json FrameJson(const CaptureFrameQuality& q) {
  nlohmann::ordered_json f;
  f["frame"] = q.frame;
  nlohmann::ordered_json flags = nlohmann::ordered_json::array();
  if (q.front_lost) flags.push_back("front_silhouette_lost");
  if (q.side_lost) flags.push_back("side_silhouette_lost");
  if (q.merged) flags.push_back("silhouette_merged");
  if (q.cut_by_border) flags.push_back("cut_by_border");
  if (q.inferred()) flags.push_back("extremity_inferred");
  f["flags"] = flags;
  for (size_t k = 0; k < kLabels.size(); ++k) f["points"][kLabels[k]] = PointOriginName(q.origin[k]);
  f["residual_cm"] = std::round(q.residual_m * 1000) / 10;
  return f;
}

}  // namespace

CaptureClipBuilder::CaptureClipBuilder(const rig::Skeleton& skeleton, double frame_time_s, double residual_scale_m)
    : residual_scale_m_(residual_scale_m) {
  clip_.skeleton = skeleton;
  clip_.frame_time_s = frame_time_s;
}

void CaptureClipBuilder::Reserve(long frames) {
  if (frames <= 0) return;
  const size_t n = static_cast<size_t>(frames);
  clip_.poses.reserve(n);
  pose_frames_.reserve(n);
  if (confidence_) clip_.confidence.reserve(n * clip_.skeleton.joints.size());
}

void CaptureClipBuilder::Append(PoseFrame p) {
  const size_t n = clip_.skeleton.joints.size();
  if (p.confidence.size() != n && confidence_) {
    confidence_ = false;  // MakeClip keeps a confidence table only when every pose has one
    clip_.confidence.clear();
    clip_.confidence.shrink_to_fit();
  }
  // MakeClip: a gap in the frames holds the previous pose, with no confidence.
  while (!pose_frames_.empty() && clip_.num_frames() < p.frame - pose_frames_.front()) {
    clip_.poses.push_back(clip_.poses.back());
    if (confidence_) clip_.confidence.insert(clip_.confidence.end(), n, 0.0f);
  }
  pose_frames_.push_back(p.frame);
  clip_.poses.push_back(std::move(p.pose));
  if (confidence_) {
    // MakeCaptureClip: scaled by the frame's residual.
    const double r = p.residual_m / residual_scale_m_;
    const float scale = static_cast<float>(1.0 / (1.0 + r * r));
    for (float c : p.confidence) clip_.confidence.push_back(c * scale);
  }
}

void CaptureClipBuilder::KeepFrames(int begin, int end) {
  // The poses kept are those of frames begin..end; the clip then spans the first to the last
  // of them, gaps filled as before.
  auto first = std::lower_bound(pose_frames_.begin(), pose_frames_.end(), begin);
  auto last = std::upper_bound(pose_frames_.begin(), pose_frames_.end(), end);
  const size_t n = clip_.skeleton.joints.size();
  if (first == last) {
    clip_.poses.clear();
    clip_.confidence.clear();
    pose_frames_.clear();
    return;
  }
  const int origin = pose_frames_.front();
  const size_t from = static_cast<size_t>(*first - origin), to = static_cast<size_t>(*(last - 1) - origin) + 1;
  clip_.poses.erase(clip_.poses.begin() + static_cast<std::ptrdiff_t>(to), clip_.poses.end());
  clip_.poses.erase(clip_.poses.begin(), clip_.poses.begin() + static_cast<std::ptrdiff_t>(from));
  if (confidence_) {
    clip_.confidence.erase(clip_.confidence.begin() + static_cast<std::ptrdiff_t>(to * n), clip_.confidence.end());
    clip_.confidence.erase(clip_.confidence.begin(), clip_.confidence.begin() + static_cast<std::ptrdiff_t>(from * n));
  }
  pose_frames_.erase(last, pose_frames_.end());
  pose_frames_.erase(pose_frames_.begin(), first);
}

rig::Clip CaptureClipBuilder::Release() {
  rig::Clip clip = std::move(clip_);
  clip_ = rig::Clip{};
  clip_.skeleton = clip.skeleton;
  clip_.frame_time_s = clip.frame_time_s;
  pose_frames_.clear();
  confidence_ = true;
  if (clip.poses.empty()) clip.confidence.clear();
  return clip;
}

void StreamCaptureReportJson(const CaptureSummary& s, const exporters::ByteSink& sink) {
  // FormatCaptureReportJson's report with an empty "per_frame", then the frames one at a time,
  // indented as nlohmann's dump(1) indents them two levels down.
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
  j["per_frame"] = nlohmann::ordered_json::array();
  std::string text = j.dump(1);  // ends in "[]\n}"
  if (s.frames.empty()) {
    sink(text + "\n");
    return;
  }
  text.erase(text.size() - 4);
  text += '[';
  for (size_t i = 0; i < s.frames.size(); ++i) {
    text += i == 0 ? "\n  " : ",\n  ";
    for (char ch : FrameJson(s.frames[i]).dump(1)) {
      text += ch;
      if (ch == '\n') text += "  ";
    }
    if (text.size() >= (size_t{1} << 16)) {
      sink(text);
      text.clear();
    }
  }
  text += "\n ]\n}\n";
  sink(text);
}

}  // namespace geomocap::pipeline
