#include "geomocap/pipeline/capture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "geomocap/core/percentile.h"

namespace geomocap::pipeline {

const char* PointOriginName(PointOrigin origin) {
  switch (origin) {
    case PointOrigin::kNotSeen: return "not_seen";
    case PointOrigin::kHeld: return "held";
    case PointOrigin::kOneView: return "one_view";
    case PointOrigin::kBothViews: return "both_views";
  }
  return "?";
}

bool CaptureFrameQuality::inferred() const {
  return std::any_of(origin.begin(), origin.end(), [](PointOrigin o) { return o == PointOrigin::kNotSeen || o == PointOrigin::kHeld; });
}

struct CaptureRunner::State {
  CaptureOptions options;
  bool two_views = false;
  std::array<segment::Segmenter, 2> segmenters;
  Track3dRunner track;
  Pose3dRunner poser;
  CaptureViewFrame front, side;
  fusion::TrackedFrame3d points;

  State(const CaptureOptions& o, bool two, Pose3dRunner p)
      : options(o), two_views(two), segmenters{segment::Segmenter(o.segment), segment::Segmenter(o.segment)}, track(o.track),
        poser(std::move(p)) {}
};

CaptureRunner::CaptureRunner() = default;
CaptureRunner::CaptureRunner(CaptureRunner&&) noexcept = default;
CaptureRunner& CaptureRunner::operator=(CaptureRunner&&) noexcept = default;
CaptureRunner::~CaptureRunner() = default;

StatusOr<CaptureRunner> CaptureRunner::Create(const rig::RigDefinition& rig, const rig::BoneMap& map, const CaptureOptions& options,
                                              bool two_views) {
  Pose3dOptions po = options.pose;
  po.one_camera = !two_views;
  if (!(options.residual_scale_m > 0)) return InvalidArgumentError("capture: residual_scale_m must be positive");
  auto poser = Pose3dRunner::Create(rig, map, po);
  if (!poser.ok()) return poser.status();
  CaptureRunner runner;
  runner.state_ = std::make_unique<State>(options, two_views, std::move(*poser));
  runner.state_->options.pose = po;
  GEOMOCAP_RETURN_IF_ERROR(runner.state_->segmenters[0].Validate());
  GEOMOCAP_RETURN_IF_ERROR(runner.state_->track.Validate());
  return runner;
}

Status CaptureRunner::SetBackground(int view, const cv::Mat& plate) {
  return state_->segmenters[static_cast<size_t>(view != 0)].SetBackground(plate);
}

Status CaptureRunner::LearnBackground(int view, const std::vector<cv::Mat>& frames) {
  return state_->segmenters[static_cast<size_t>(view != 0)].LearnBackground(frames);
}

Status CaptureRunner::Push(int frame, const cv::Mat& front, const cv::Mat& side, std::vector<PoseFrame>* ready,
                           CaptureFrameQuality* quality) {
  State& s = *state_;
  if (s.two_views && side.empty()) return InvalidArgumentError("frame " + std::to_string(frame) + ": the side view has no frame");
  GEOMOCAP_RETURN_IF_ERROR(s.segmenters[0].Apply(front, frame, &s.front.mask, &s.front.report).WithContext("front view: "));
  if (s.two_views) {
    GEOMOCAP_RETURN_IF_ERROR(s.segmenters[1].Apply(side, frame, &s.side.mask, &s.side.report).WithContext("side view: "));
  }
  // A view with no person is an empty frame to the trackers (no detections), not a frame of
  // segmentation noise: the points are then held or left to the body model, and flagged.
  if (s.front.report.missing) s.front.mask.setTo(0);
  if (s.two_views && s.side.report.missing) s.side.mask.setTo(0);
  GEOMOCAP_RETURN_IF_ERROR(s.track.Run(s.front.mask, s.two_views ? s.side.mask : cv::Mat(), frame, &s.points));
  const size_t before = ready->size();
  // The image fit sees each view's person (the labeller's kept silhouette).
  PoseImages images;
  for (int v = 0; v < (s.two_views ? 2 : 1); ++v) {
    const TrackLabeller& labeller = v == 0 ? s.track.front() : s.track.side();
    if (!labeller.candidates().empty()) images.views[static_cast<size_t>(v)] = {&labeller.silhouette(), labeller.candidates().silhouette.bounding_box};
  }
  GEOMOCAP_RETURN_IF_ERROR(s.poser.Push(frame, s.points, images, ready));

  CaptureFrameQuality& q = *quality;
  q = CaptureFrameQuality{};
  q.frame = frame;
  q.front_lost = s.front.report.missing;
  q.side_lost = s.two_views && s.side.report.missing;
  q.merged = s.front.report.merged || (s.two_views && s.side.report.merged);
  q.cut_by_border = s.front.report.cut_by_border || (s.two_views && s.side.report.cut_by_border);
  for (int k = 0; k < fusion::kNumLabels; ++k) {
    const auto& p = s.points.points[static_cast<size_t>(k)];
    PointOrigin o = PointOrigin::kNotSeen;
    if (p) {
      switch (p->source) {
        case fusion::Source::kBothViews: o = PointOrigin::kBothViews; break;
        case fusion::Source::kFrontOnly:
        case fusion::Source::kSideOnly: o = PointOrigin::kOneView; break;
        case fusion::Source::kHeld: o = PointOrigin::kHeld; break;
      }
    }
    q.origin[static_cast<size_t>(k)] = o;
  }
  if (ready->size() > before) {
    const PoseFrame& p = ready->back();
    q.residual_m = p.residual_m;
    q.silhouette_iou = p.silhouette_iou;
    q.label_distance = p.label_distance;
    q.foot_contact = p.foot_contact;
    for (double iou : p.silhouette_iou) q.poor_fit = q.poor_fit || (iou >= 0 && iou < s.options.poor_fit_iou);
    q.poor_fit = q.poor_fit || p.label_distance > s.options.poor_fit_label_distance;
  }
  return Status::Ok();
}

Status CaptureRunner::Finish(std::vector<PoseFrame>* ready) { return state_->poser.Finish(ready); }

const CaptureViewFrame& CaptureRunner::front() const { return state_->front; }
const CaptureViewFrame& CaptureRunner::side() const { return state_->side; }
const TrackLabeller& CaptureRunner::front_labeller() const { return state_->track.front(); }
const label::TrackedFrame& CaptureRunner::front_labels() const { return state_->track.front_labels(); }
const label::TrackedFrame& CaptureRunner::side_labels() const { return state_->track.side_labels(); }
const fusion::TrackedFrame3d& CaptureRunner::points() const { return state_->points; }
const Pose3dRunner& CaptureRunner::poser() const { return state_->poser; }
const CaptureOptions& CaptureRunner::options() const { return state_->options; }

rig::Clip MakeCaptureClip(const Pose3dRunner& poser, const std::vector<PoseFrame>& poses, double frame_time_s, double residual_scale_m) {
  rig::Clip clip = MakeClip(poser.skeleton(), poses, frame_time_s);
  if (clip.confidence.empty() || poses.empty()) return clip;
  const size_t joints = clip.skeleton.joints.size();
  for (const PoseFrame& p : poses) {
    const size_t f = static_cast<size_t>(p.frame - poses.front().frame);
    const double r = p.residual_m / residual_scale_m;
    const float scale = static_cast<float>(1.0 / (1.0 + r * r));
    for (size_t j = 0; j < joints; ++j) clip.confidence[f * joints + j] *= scale;
  }
  return clip;
}

long CaptureSummary::lost_frames() const {
  return std::count_if(frames.begin(), frames.end(), [](const CaptureFrameQuality& q) { return q.lost(); });
}
long CaptureSummary::merged_frames() const {
  return std::count_if(frames.begin(), frames.end(), [](const CaptureFrameQuality& q) { return q.merged; });
}
long CaptureSummary::poor_fit_frames() const {
  return std::count_if(frames.begin(), frames.end(), [](const CaptureFrameQuality& q) { return q.poor_fit; });
}
double CaptureSummary::median_silhouette_iou(int view) const {
  std::vector<double> v;
  for (const CaptureFrameQuality& q : frames) {
    if (q.silhouette_iou[static_cast<size_t>(view != 0)] >= 0) v.push_back(q.silhouette_iou[static_cast<size_t>(view != 0)]);
  }
  return v.empty() ? -1 : Percentile(v, 0.5);
}
double CaptureSummary::median_label_distance() const {
  std::vector<double> v;
  for (const CaptureFrameQuality& q : frames) {
    if (q.label_distance >= 0) v.push_back(q.label_distance);
  }
  return v.empty() ? -1 : Percentile(v, 0.5);
}
long CaptureSummary::inferred_frames() const {
  return std::count_if(frames.begin(), frames.end(), [](const CaptureFrameQuality& q) { return q.inferred(); });
}
std::array<long, fusion::kNumLabels> CaptureSummary::inferred_by_label() const {
  std::array<long, fusion::kNumLabels> n{};
  for (const CaptureFrameQuality& q : frames) {
    for (size_t k = 0; k < n.size(); ++k) n[k] += q.origin[k] == PointOrigin::kNotSeen || q.origin[k] == PointOrigin::kHeld ? 1 : 0;
  }
  return n;
}

}  // namespace geomocap::pipeline
