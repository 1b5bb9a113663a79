// Two synchronised mask sequences, a frontal and a lateral view (thesis 4.1), to 3D crucial
// points: each view through the Bayesian tracker (labels and silhouette measures), the views
// fused (fusion/two_view.h) and tracked in 3D. Used by `geomocap track3d`.
#pragma once

#include <array>
#include <span>
#include <string>

#include <opencv2/core.hpp>

#include <filesystem>
#include <optional>
#include <vector>

#include "geomocap/fusion/two_view.h"
#include "geomocap/pipeline/track_labeller.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::pipeline {

struct Track3dOptions {
  TrackLabelOptions front, side;  // per view (the side view may use another profile)
  fusion::FusionOptions fusion;
  fusion::Tracker3dOptions tracker;
  // What each view's coordinates are divided by (thesis 4.1 leaves the views uncalibrated):
  //   kSilhouette  each frame's silhouette height, as the thesis words it; raised arms make
  //                the silhouette taller and so shrink the whole body
  //   kStanding    the median silhouette height of the first `standing_frames` frames: right
  //                while the subject stays at one distance, wrong when they walk toward the
  //                camera or it zooms
  //   kHead        the head point's height above the silhouette's bottom, this frame (the last
  //                such height while the head is not placed on a candidate, the silhouette's
  //                before any): neither raised arms nor a change of distance fool it
  enum class Scale { kSilhouette, kStanding, kHead };
  Scale scale = Scale::kHead;  // measured against the other two: docs/ACCURACY.md
  int standing_frames = 10;
};

// "silhouette", "standing", "head" (for options parsers); false for anything else.
bool ParseViewScale(const std::string& name, Track3dOptions::Scale* scale);
const char* ViewScaleName(Track3dOptions::Scale scale);

// A view's labels and silhouette as fusion input. The reliability stands in for eq. 4.1 with
// the Bayesian tracker, which has no skeleton: 5 + the labels placed on a candidate this frame
// (detected or tracked, not inferred), so 10 when all five are.
fusion::ViewFrame ToViewFrame(const TrackLabeller& labeller, const label::TrackedFrame& frame);

class Track3dRunner {
 public:
  explicit Track3dRunner(const Track3dOptions& options);
  Status Validate() const;
  // One frame of each view (CV_8UC1, non-zero = person). An empty `side_mask` on every frame:
  // one camera, the depth of every point 0 (the silhouette's centre plane) and left to the
  // body model.
  Status Run(const cv::Mat& front_mask, const cv::Mat& side_mask, int frame, fusion::TrackedFrame3d* out);
  const TrackLabeller& front() const { return front_; }
  const TrackLabeller& side() const { return side_; }
  // The last frame's labels per view.
  const label::TrackedFrame& front_labels() const { return front_labels_; }
  const label::TrackedFrame& side_labels() const { return side_labels_; }

 private:
  Track3dOptions options_;
  TrackLabeller front_, side_;
  fusion::Tracker3d tracker_;
  label::TrackedFrame front_labels_, side_labels_;

 public:
  struct StandingHeight {
    std::vector<float> seen;  // kStanding: the first standing_frames silhouette heights, px
    float px = 0;             // their median, or kHead's last head height
  };

 private:
  StandingHeight front_height_, side_height_;
  // The first frame's silhouette reference per view (centre x, bottom y), for the travel.
  std::optional<std::array<float, 2>> front_origin_, side_origin_;
};

// "frame,label,x,y,z,source": source is both, front, side or held; coordinates in subject
// heights (DESIGN.md axes: X the subject's left, Y up from the soles, Z toward the front
// camera), or metres when `height_m` > 0.
inline constexpr char kPoints3dCsvHeader[] = "frame,label,x,y,z,source";
void AppendPoints3dRows(int frame, const fusion::TrackedFrame3d& points, double height_m, std::string* csv);

// The roles the five labels end at, in label order: head top, hand tips, toe tips.
inline constexpr std::array<rig::BoneRole, fusion::kNumLabels> kExtremityRoles = {
    rig::BoneRole::kHeadTop, rig::BoneRole::kLeftHandTip, rig::BoneRole::kRightHandTip, rig::BoneRole::kLeftToe,
    rig::BoneRole::kRightToe};


}  // namespace geomocap::pipeline
