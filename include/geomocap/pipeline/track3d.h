// Two synchronised mask sequences, a frontal and a lateral view (thesis 4.1), to 3D crucial
// points: each view through the Bayesian tracker (labels and silhouette measures), the views
// fused (fusion/two_view.h) and tracked in 3D. Used by `geomocap track3d`.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include <filesystem>
#include <vector>

#include "geomocap/fusion/two_view.h"
#include "geomocap/pipeline/track_eval.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::pipeline {

struct Track3dOptions {
  TrackLabelOptions front, side;  // per view (the side view may use another profile)
  fusion::FusionOptions fusion;
  fusion::Tracker3dOptions tracker;
};

// A view's labels and silhouette as fusion input. The reliability stands in for eq. 4.1 with
// the Bayesian tracker, which has no skeleton: 5 + the labels placed on a candidate this frame
// (detected or tracked, not inferred), so 10 when all five are.
fusion::ViewFrame ToViewFrame(const TrackLabeller& labeller, const label::TrackedFrame& frame);

class Track3dRunner {
 public:
  explicit Track3dRunner(const Track3dOptions& options);
  Status Validate() const;
  // One frame of each view (CV_8UC1, non-zero = person).
  Status Run(const cv::Mat& front_mask, const cv::Mat& side_mask, int frame, fusion::TrackedFrame3d* out);
  const TrackLabeller& front() const { return front_; }
  const TrackLabeller& side() const { return side_; }

 private:
  Track3dOptions options_;
  TrackLabeller front_, side_;
  fusion::Tracker3d tracker_;
  label::TrackedFrame front_labels_, side_labels_;
};

// "frame,label,x,y,z,source": source is both, front, side or held; coordinates in subject
// heights (DESIGN.md axes: X the subject's left, Y up from the soles, Z toward the front
// camera), or metres when `height_m` > 0.
inline constexpr const char* kPoints3dCsvHeader = "frame,label,x,y,z,source";
void AppendPoints3dRows(int frame, const fusion::TrackedFrame3d& points, double height_m, std::string* csv);

struct Track3dLabelError {
  std::string label;
  long samples = 0;
  double median_cm = 0, p90_cm = 0;
};

struct Track3dEvalResult {
  std::vector<Track3dLabelError> rows;  // head, hands, feet
  long frames = 0;
  long both = 0, one_view = 0, held = 0, key_frames = 0;  // point counts by source
};

// Runs the two views' masks/ through the fusion and compares each point with truth.json's 3D
// joint of its extremity (head top, hand tips, toes: through `truth_map`), in cm for a subject
// of `height_m`. The fusion is uncalibrated, so each frame is aligned by the translation that
// best fits its points (their mean offset) before the errors are taken.
StatusOr<Track3dEvalResult> EvaluateTrack3d(const std::filesystem::path& front_view, const std::filesystem::path& side_view,
                                            const Track3dOptions& options, const rig::BoneMap& truth_map, double height_m);

}  // namespace geomocap::pipeline
