// The capture's long-input side: the clip grown pose by pose, and the report written frame by
// frame (docs/PERFORMANCE.md, "Long inputs").
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "geomocap/pipeline/capture.h"
#include "capture_report_json.h"

namespace geomocap::pipeline {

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
  nlohmann::ordered_json j = report_json::Header(s);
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
    for (char ch : report_json::Frame(s.frames[i]).dump(1)) {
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
