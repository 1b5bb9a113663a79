// 3D crucial points (two views, or one) to a pose of the vitruvian rig every frame, and so to a
// Clip (thesis 4.2 in 3D; issue "two-view 3D"): the 3D IK of ik/solver.h driven by the tracked
// extremities and the silhouettes' centre of gravity, on the rig's proportions or (on request)
// the subject's limb proportions fitted from the first frames and then fixed for the clip.
//
// Targets per frame, in metres (points in subject heights times height_m):
//   head, hands, feet  the rig's head top, hand tips and toe tips (bone map roles); weight by
//                      where the point came from: both views 1, one view 0.5 with its guessed
//                      coordinate at a quarter of that, held by the tracker 0.2
//   centre of gravity  a point above the hips at centre_height, weight 0.3: without it the
//                      root may float anywhere the extremities allow
//   root motion        every target moved by the silhouettes' travel (TrackedFrame3d::travel)
//   one camera         every target's depth weight is 0: depth comes from the priors (the
//                      warm start and the rest pose), as the thesis's 2D model has none
//
// Proportions: the first proportion_frames are solved on the rig's proportions; per limb, the
// distance from its anchor (shoulder, hip) to its extremity point seen in both views, over the
// limb's straight length, gives its scale: the 90th percentile for the arms (a hand reaches its
// full length now and then), the median of the frames a foot stands on the floor for the legs
// (a standing leg is straight; a pointed foot reaches further than the rest pose's), within
// [1 - proportion_range, 1 + proportion_range]. The trunk and head take up the rest of the
// standing height, so the body stays 1 height tall. Those frames are solved again on the fitted
// body; every later frame once.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/fusion/two_view.h"
#include "geomocap/ik/solver.h"
#include "geomocap/pipeline/track3d.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::pipeline {

struct Pose3dOptions {
  double height_m = 1.75;  // the subject: the rig's unit and the clip's scale, metres
  // Tracked points miss the rig by centimetres whatever the pose, so a solve would polish a
  // residual that will not shrink: 20 iterations, and a restart from the neutral pose only for
  // a miss of 5 cm (a limb folded the wrong way). Measured on the two-view benchmarks: the
  // same errors as 100 iterations at a third of the time.
  ik::Solver::Options solver = [] {
    ik::Solver::Options o;
    o.max_iterations = 20;
    o.function_tolerance = 1e-6;
    o.restart_residual = 0.05;
    return o;
  }();
  double both_views_weight = 1.0;
  double one_view_weight = 0.5;     // a point seen in one view: the other coordinate is a guess...
  double guessed_axis_weight = 0.25;  // ... weighted this much more lightly
  double held_weight = 0.2;         // a point the 3D tracker holds (lost in both views)
  double centre_weight = 0.3;
  double centre_height = 0.55;      // where the silhouette's centre of gravity sits, fraction of height
  bool one_camera = false;          // no side view: every target's depth is free
  // The first frames the limb proportions are fitted on; 0: the rig's own. Off by default, as
  // measured (docs/ACCURACY.md): the fit moves elbows and knees closer on most sequences but
  // costs flexion accuracy, which near a straight limb changes by degrees for a length off by
  // half a percent, more than the fit's own error.
  int proportion_frames = 0;
  double proportion_range = 0.15;
  bool IsValid(std::string* error) const;
};

// Scales of the rig's segments fitted to the subject (1 = the rig's proportions).
struct BodyProportions {
  double arms = 1;   // upper arm, forearm, hand
  double legs = 1;   // thigh, shin, foot
  double trunk = 1;  // pelvis, spine, neck, head and shoulder girdle: the rest of the height
};

struct PoseFrame {
  int frame = -1;
  rig::Pose pose;        // on Pose3dRunner::skeleton(), metres
  double residual_m = 0;  // RMS target miss
  int targets = 0;        // extremities used (0..5)
  double solve_ms = 0;    // wall time of this frame's solve(s)
  // Per joint of skeleton(), in [0, 1]: where the point that places it came from. A limb's
  // joints (from the extremity up to the trunk) take their extremity's: both views 1, one view
  // 0.5, held by the tracker 0.2, not seen 0 (the neck is the head's limb); the trunk takes the centre of gravity's
  // (1 from two views, 0.5 from one camera, 0 without a silhouette).
  std::vector<float> confidence;
};

class Pose3dRunner {
 public:
  // `rig` in fractions of height (rigs/vitruvian.json), `map` its roles. InvalidArgument for
  // bad options, NotFound/DataError naming the role the map cannot resolve.
  static StatusOr<Pose3dRunner> Create(const rig::RigDefinition& rig, const rig::BoneMap& map, const Pose3dOptions& options);

  // One frame's points (Tracker3d's output, with its centre). Appends to `ready` the poses now
  // solved: none while the first proportion_frames are buffered, then all of those at once,
  // then one per call (with proportion_frames 0, one per call from the start).
  Status Push(int frame, const fusion::TrackedFrame3d& points, std::vector<PoseFrame>* ready);
  // Solves whatever is still buffered (a clip shorter than proportion_frames).
  Status Finish(std::vector<PoseFrame>* ready);

  // The skeleton the poses are on: the rig in metres with the fitted proportions (the rig's
  // own until the proportions are fitted).
  const rig::Skeleton& skeleton() const { return skeleton_; }
  const std::vector<rig::JointLimits>& limits() const { return rig_.limits; }
  const BodyProportions& proportions() const { return proportions_; }
  // Role -> joint on skeleton().
  const rig::ResolvedBoneMap& roles() const { return roles_; }

 private:
  Pose3dRunner() = default;
  void BuildSkeleton();
  std::vector<float> Confidence(const fusion::TrackedFrame3d& points) const;
  std::vector<ik::Target> Targets(const fusion::TrackedFrame3d& points) const;
  Status SolveFrame(int frame, const fusion::TrackedFrame3d& points, PoseFrame* out);
  Status FitProportions();

  rig::RigDefinition rig_;  // fractions of height
  Pose3dOptions options_;
  rig::ResolvedBoneMap roles_{};
  BodyProportions proportions_;
  rig::Skeleton skeleton_;  // metres, scaled
  std::optional<ik::Solver> solver_;
  rig::Pose warm_;
  bool fitted_ = false;
  std::vector<std::pair<int, fusion::TrackedFrame3d>> buffered_;
  std::vector<int> limb_of_joint_;  // label whose extremity places the joint; -1: the trunk
};

// The poses as a clip on `skeleton` at `frame_time_s`; frames missing from `poses` (a gap in
// the frame numbers) repeat the previous pose, so clip time stays video time. The clip carries
// the poses' confidence when every pose has it, 0 on repeated frames.
rig::Clip MakeClip(const rig::Skeleton& skeleton, const std::vector<PoseFrame>& poses, double frame_time_s);

// "frame,joint,x,y,z": every joint's world position, metres (DESIGN.md axes).
inline constexpr char kJoints3dCsvHeader[] = "frame,joint,x,y,z";
void AppendJoints3dRows(const rig::Skeleton& skeleton, const PoseFrame& pose, std::string* csv);

enum class Pose3dInput {
  kTracked,    // our 3D points: both views through the tracker and the fusion (or one view)
  kTruthTips,  // the rendered body's true extremity ends (roles_3d), and its hips for the centre
};

struct Pose3dEvalOptions {
  Track3dOptions track;  // the views' trackers and the fusion (kTracked)
  Pose3dOptions pose;
  Pose3dInput input = Pose3dInput::kTracked;
};

struct Pose3dEvalRow {
  std::string what;  // "extremity ends", "wrists and ankles", ..., "elbow angle"
  std::string unit;  // "cm" or "deg"
  long samples = 0;
  double median = 0, p90 = 0;
};

struct Pose3dEvalResult {
  long frames = 0;
  std::vector<Pose3dEvalRow> rows;
  long frames_outside_limits = 0;  // any joint outside its limits (ik::WithinLimits)
  double solve_ms_median = 0;      // per frame, warm
  BodyProportions proportions;
};

// The rig posed on a rendered sequence (front view `front_view`, side view `side_view`, or an
// empty path for one camera) against the body's true role points (truth.json roles_3d), for a
// subject of options.pose.height_m: distances in cm after aligning each frame by the mean
// offset of the compared points (the fusion is uncalibrated; the truth input is aligned the
// same way for comparison), elbow and knee flexion in degrees (the angle between the two
// bones, whatever the skeleton), and the frames where a joint leaves its limits.
StatusOr<Pose3dEvalResult> EvaluatePose3d(const std::filesystem::path& front_view, const std::filesystem::path& side_view,
                                          const rig::RigDefinition& rig, const rig::BoneMap& map, const Pose3dEvalOptions& options);

}  // namespace geomocap::pipeline
