// Video to clip, the whole chain for one person (`geomocap capture`): each view's colour frames
// segmented against its background (segment/), the silhouettes' crucial points labelled by
// the Bayesian tracker and fused in 3D (Track3dRunner: two views, or one camera), the
// vitruvian rig posed on them (Pose3dRunner); then, over the whole clip, the clean-up an
// animator expects: the ground plane, foot locking and smoothing.
//
// Streaming: frames go through one at a time and none is kept, so memory does not grow with
// the video's length except by the clip (one pose and its confidences per frame, about 1 kB),
// which the offline clean-up needs whole, and the per-frame quality flags (about 50 bytes). The
// poses go into the clip as they are solved (CaptureClipBuilder), and the outputs are streamed
// to their files (exporters::StreamBvh, StreamGlb, StreamCaptureReportJson), never built whole
// in memory (docs/PERFORMANCE.md, "Long inputs").
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/cleanup/clip_cleanup.h"
#include "geomocap/core/status.h"
#include "geomocap/exporters/bvh_writer.h"  // ByteSink
#include "geomocap/pipeline/pose3d.h"
#include "geomocap/pipeline/track3d.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/segment/segmenter.h"

namespace geomocap::pipeline {

struct CaptureOptions {
  segment::SegmentOptions segment;  // both views
  Track3dOptions track;
  Pose3dOptions pose;  // pose.one_camera is set by the runner from the views it is given
  // A frame's confidence is scaled by 1 / (1 + (residual / residual_scale_m)^2): the IK's RMS
  // miss of its targets says how far the rig could follow what the views saw.
  double residual_scale_m = 0.05;
  // A frame's fit is flagged poor (CaptureFrameQuality::poor_fit) when the fitted body's
  // silhouette IoU in a view falls below poor_fit_iou or the labels lie farther than
  // poor_fit_label_distance (fraction of the height, mean) from their extremities.
  double poor_fit_iou = 0.6;
  double poor_fit_label_distance = 0.05;
};

// Where a frame's extremity came from, worst first.
enum class PointOrigin { kNotSeen, kHeld, kOneView, kBothViews };
const char* PointOriginName(PointOrigin origin);

// What went into one frame, so that no bad frame is hidden.
struct CaptureFrameQuality {
  int frame = -1;  // the input's frame index
  bool front_lost = false, side_lost = false;  // no person in that view (segment: missing)
  bool merged = false;         // a view's silhouette merged with something (segment: merged)
  bool cut_by_border = false;  // a view's silhouette touches the image border
  // Per label (head, left hand, right hand, left foot, right foot). One camera: a point the
  // front view saw counts as kOneView.
  std::array<PointOrigin, fusion::kNumLabels> origin{};
  double residual_m = 0;  // the IK's RMS target miss
  // The fit against the images, no truth needed (PoseFrame): per view (front, side) the
  // projected body's IoU with the silhouette, and the labels' mean distance from their
  // extremities on the fitted body, fraction of the height; -1: not measured.
  std::array<double, 2> silhouette_iou{-1, -1};
  double label_distance = -1;
  bool poor_fit = false;  // below CaptureOptions::poor_fit_iou or above poor_fit_label_distance
  std::array<bool, 2> foot_contact{};  // left, right foot found standing in the image (PoseFrame)
  bool lost() const { return front_lost || side_lost; }
  // Some extremity was not seen in this frame: held from earlier or guessed by the rig.
  bool inferred() const;
};

// One view's share of a frame, for overlays: the frame as decoded, its mask, its labels.
struct CaptureViewFrame {
  cv::Mat mask;  // CV_8UC1, 255 = person
  segment::FrameReport report;
};

class CaptureRunner {
 public:
  // `rig` and `map` as Pose3dRunner::Create; `two_views` false: one camera.
  static StatusOr<CaptureRunner> Create(const rig::RigDefinition& rig, const rig::BoneMap& map, const CaptureOptions& options,
                                        bool two_views);
  CaptureRunner(CaptureRunner&&) noexcept;
  CaptureRunner& operator=(CaptureRunner&&) noexcept;
  ~CaptureRunner();

  // Each view's background before the first Push: a plate of the empty scene, or learnt from
  // frames (Segmenter::LearnBackground). `view` 0 front, 1 side.
  Status SetBackground(int view, const cv::Mat& plate);
  Status LearnBackground(int view, const std::vector<cv::Mat>& frames);

  // One frame of each view (BGR CV_8UC3; `side` empty with one camera). Appends the poses now
  // solved to `ready` (one per call) and describes the frame in `quality`. Errors name the
  // frame.
  Status Push(int frame, const cv::Mat& front, const cv::Mat& side, std::vector<PoseFrame>* ready,
              CaptureFrameQuality* quality);
  Status Finish(std::vector<PoseFrame>* ready);

  const CaptureViewFrame& front() const;
  const CaptureViewFrame& side() const;
  const TrackLabeller& front_labeller() const;
  const label::TrackedFrame& front_labels() const;
  const label::TrackedFrame& side_labels() const;  // empty with one camera
  const fusion::TrackedFrame3d& points() const;
  const Pose3dRunner& poser() const;
  const CaptureOptions& options() const;

 private:
  CaptureRunner();
  struct State;
  std::unique_ptr<State> state_;
};

// The clip from the solved poses, with the confidence scaled by each frame's residual.
rig::Clip MakeCaptureClip(const Pose3dRunner& poser, const std::vector<PoseFrame>& poses, double frame_time_s,
                          double residual_scale_m);

// MakeCaptureClip grown a pose at a time, as the poses are solved, so that they are not held
// twice (a vector of PoseFrames, then the clip). Poses in increasing frame order.
class CaptureClipBuilder {
 public:
  CaptureClipBuilder(const rig::Skeleton& skeleton, double frame_time_s, double residual_scale_m);
  // Room for `frames` poses (the video's frame count when known): an hour's tables are then
  // not doubled past their size as they grow.
  void Reserve(long frames);
  void Append(PoseFrame pose);
  // Keeps the poses of frames begin..end (inclusive), as if those outside had never been
  // appended.
  void KeepFrames(int begin, int end);
  // The clip: frame for frame MakeCaptureClip's on the same poses. Leaves the builder empty.
  rig::Clip Release();

 private:
  rig::Clip clip_;
  double residual_scale_m_;
  bool confidence_ = true;       // every pose so far had one confidence per joint
  std::vector<int> pose_frames_;  // the input frame of each appended pose (the clip fills gaps)
};

// The clean-up the capture runs on its clip (cleanup/clip_cleanup.h), under the names the
// capture's jobs, runners and front ends configure it by.
using cleanup::CleanupOptions;
using cleanup::CleanupReport;
using cleanup::CleanUpClip;
using cleanup::FootLockMode;
using cleanup::MeanContactSlide;
using cleanup::ParseSmoothLevel;
using cleanup::SetSmoothing;
using cleanup::SmoothLevel;
using cleanup::Smoother;

// A clip file the capture wrote, as the report describes it: the format, its axes and unit
// ("+Y", "+Z", "m"), and the tool the target preset is for ("" for a rig file's clip).
struct CaptureOutput {
  std::string path, format, up, forward, unit, target;
};

struct CaptureSummary {
  std::string input, side_input;
  double fps = 0;
  std::vector<CaptureOutput> outputs;  // the clip's files, for the report (empty: not listed)
  std::vector<CaptureFrameQuality> frames;
  CleanupReport cleanup;
  std::vector<std::string> warnings;  // the decoders' and the clean-up's
  long lost_frames() const;
  long merged_frames() const;
  long inferred_frames() const;
  long poor_fit_frames() const;
  // Medians over the frames that measured them (-1 when none): the front view's fitted-body
  // IoU (view 1: the side's) and the labels' distance from the body, fraction of the height.
  double median_silhouette_iou(int view = 0) const;
  double median_label_distance() const;
  // Frames where label k was not seen (held or not seen at all).
  std::array<long, fusion::kNumLabels> inferred_by_label() const;
};

// The JSON report: the input, the per-frame quality flags, the clean-up's figures.
std::string FormatCaptureReportJson(const CaptureSummary& summary);
// FormatCaptureReportJson's bytes handed to `sink` a frame at a time, so that an hour's report
// (90,000 frames) is never a JSON tree in memory. The same bytes.
void StreamCaptureReportJson(const CaptureSummary& summary, const exporters::ByteSink& sink);
// One paragraph for stderr: frames lost, merged, with an extremity inferred (by label), the
// clean-up, and the first frames of each kind so that the user can look.
std::string FormatCaptureSummary(const CaptureSummary& summary);

}  // namespace geomocap::pipeline
