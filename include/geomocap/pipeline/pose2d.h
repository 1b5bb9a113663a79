// The 2D animation model (thesis 4.2.2, ik/planar_body.h) on a mask sequence: masks -> Bayesian
// tracker (labels, silhouette measures) -> planar body per frame; and its evaluation against a
// synthetic view's truth.json (the skeleton's 2D joints), with the tracker's points or the true
// extremities as input.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/ik/planar_body.h"
#include "geomocap/pipeline/track_labeller.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::pipeline {

struct Pose2dOptions {
  TrackLabelOptions track;
  ik::PlanarBody body;
  int height_frames = 10;  // the subject's standing height: median over these first frames
};

// Loads `rig_path`, its bone map and the planar limits into a body. Errors name the file.
StatusOr<ik::PlanarBody> LoadPlanarBody(const std::filesystem::path& rig_path, const std::filesystem::path& map_path,
                                        const std::filesystem::path& limits_path);

// The body model's input from the tracker: the silhouette measures and every placed label.
ik::PlanarFrame ToPlanarFrame(const label::BayesObservation& observation, const label::TrackedFrame& labels);

// One frame at a time, in order.
class Pose2dRunner {
 public:
  explicit Pose2dRunner(const Pose2dOptions& options);
  Status Validate() const { return labeller_.Validate(); }
  // Tracks `mask` and fits the body to the labelled hands and feet, or to `points` when given
  // (head, left hand, right hand, left foot, right foot, image pixels; the evaluation's truth).
  // False, `pose` untouched, when the mask holds no silhouette.
  StatusOr<bool> Run(const cv::Mat& mask, int frame, const std::array<std::optional<Eigen::Vector2d>, 5>* points,
                     ik::PlanarBodyPose* pose);
  const TrackLabeller& labeller() const { return labeller_; }
  const label::TrackedFrame& labels() const { return labels_; }
  double height_px() const { return fitter_.height_px(); }

 private:
  TrackLabeller labeller_;
  ik::PlanarBodyFitter fitter_;
  label::TrackedFrame labels_;
};

// "frame,joint,x,y,held": one row per fitted joint (hips, neck, head_top, then per limb its
// anchor, middle and tip, e.g. left_shoulder, left_elbow, left_hand), image pixels.
inline constexpr char kPose2dCsvHeader[] = "frame,joint,x,y,held";
void AppendPose2dRows(int frame, const ik::PlanarBodyPose& pose, std::string* csv);

enum class Pose2dInput { kTracked, kTruthTips };

struct Pose2dJointError {
  std::string joint;     // "elbows", "knees", ...
  long samples = 0;
  double median_pct = 0;  // of the subject's standing height
  double p90_pct = 0;
};

struct Pose2dEvalResult {
  std::vector<Pose2dJointError> rows;
  long frames = 0;
  long limbs_held = 0;          // limb-frames without a point (pose kept from before)
  long limit_violations = 0;    // limb-frames outside their planar ranges (the model allows none)
  double height_px = 0;
};

// Runs <view_dir>/masks through the model and compares its joints with truth.json's joints_2d,
// found through `truth_map` (the bone map of the skeleton the view was rendered from).
// kTruthTips feeds the true tips of the visible extremities instead of the tracker's points.
StatusOr<Pose2dEvalResult> EvaluatePose2d(const std::filesystem::path& view_dir, const Pose2dOptions& options, Pose2dInput input,
                                          const rig::BoneMap& truth_map);

}  // namespace geomocap::pipeline
