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
//
// Fitted in the images (Fit::kImages, the default; issue 21): with the views' silhouettes
// (Push with PoseImages), the rig is fitted by ik::BodyFitter to what each camera saw, not to
// the fused points: each label where its view saw it (a point one view missed has no guessed
// coordinate, a held point no target at all), the capsule body inside each silhouette and
// covering it, and three priors of a walking person:
//   heading   while the silhouettes travel faster than walk_speed (heights per second, over
//             heading_window_s) and steadily (the same way over heading_steady_s), the
//             pelvis faces the travel: a walker seen side-on is in profile even when one
//             camera cannot see depth, and a side step or a sway is left alone
//   contact   a foot whose fitted sole point (the ball, under the toe) stayed within
//             contact_height of the floor and slower than contact_speed over the last
//             contact_window_frames solved frames stands (ik/foot_contact.h), and so does one
//             whose label stands still (contact_label_speed) at the silhouette's bottom
//             (contact_band): from the next frame on (the label's: this frame), its ball is
//             held on the floor (y = 0, the first frame's soles), its heel too while the heel
//             was that low ...
//   foot lock ... and, standing by its fitted motion, the ball held where it stood
//             (horizontally) until the fit lifts it above contact_height or pulls it
//             contact_release from there, so that the foot does not skate while the body moves
//             over it (the labels of a walk's feet jump too much to be still for long)
// Without images (Push without them) the same fitter takes the fused points as 3D targets.
// The fused points stay in the fit as 3D targets (points_weight). Fit::kPoints (--fit points)
// is the fit before issue 21: the fused points and the silhouettes' centre of gravity as 3D
// targets of ik::Solver (Ceres), kept for comparison (docs/ACCURACY.md, "Pose fit"). Either
// way, with images, each frame's fit is measured against them (PoseFrame::silhouette_iou,
// label_distance).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"
#include "geomocap/fusion/two_view.h"
#include "geomocap/ik/body_fit.h"
#include "geomocap/ik/foot_contact.h"
#include "geomocap/ik/solver.h"
#include "geomocap/ik/travel_heading.h"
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

  enum class Fit { kImages, kPoints };
  Fit fit = Fit::kImages;
  // kImages. Its `cancelled`, when empty, is solver.cancelled: one flag stops either fit
  // inside a frame (Push and Finish then return Cancelled).
  ik::BodyFitter::Options body_fit;
  // kImages: the fused points (as kPoints takes them, the centre of gravity included) as 3D
  // targets too, their weights times this; 0: the images alone. They keep the fit in the
  // basin the points give (the trunk where the silhouette's mass is, depth where two views
  // agree), which the image terms then refine: on the round trips of docs/ACCURACY.md 1
  // beat 0 (two-view jumping jacks 1.9 % against 4.3 %) and 0.3 or 3 on most clips.
  double points_weight = 1;
  double radius_scale = 1.0;         // the capsule body's radii (ik::MakeBodyModel)
  int field_cells = 80;              // silhouette field cells over the person's height
  int cover_samples = 120;           // about this many silhouette samples to cover per view
  double frame_rate_hz = 30;         // of the frames pushed (the heading's window, speeds)
  double walk_speed = 0.2;           // heights per second (0.35 m/s at 1.75 m)
  // One camera: the travel toward it from the person's growth in the image, for the heading,
  // under a pinhole of this vertical field of view (typical of webcams and phones: 40-70).
  double assumed_fov_deg = 45;
  double heading_window_s = 0.5;
  double heading_weight = 0.05;      // of the facing term at twice walk_speed and above
  // The travel must be steady to give a heading (ik/travel_heading.h): over each earlier
  // heading_window_s of the last heading_steady_s, at least heading_steady_share of walk_speed
  // the same way (a side step or a sway faces across its travel).
  double heading_steady_s = 1.5;
  double heading_steady_share = 0.5;
  double contact_height = 0.03;      // fraction of the height (5 cm at 1.75 m)
  double contact_speed = 0.43;       // heights per second (0.75 m/s; a swinging foot moves 2-5)
  int contact_window_frames = 3;
  double contact_release = 0.023;    // fraction of the height (4 cm)
  // A foot label this close to the silhouette's bottom (fraction of the height in the image)
  // and moving less than contact_label_speed heights a frame: its sole is pulled to the floor.
  double contact_band = 0.03;
  double contact_label_speed = 0.012;
  double floor_weight = 2;           // per sole point (heel, ball), squared skeleton units
  double lock_weight = 1;            // the locked ball's horizontal position
  bool foot_lock = true;
  // Evaluation only: called on each frame's points (the input frame index) before the fit, to
  // replace what the trackers labelled (roundtrip --labels truth puts the truth's tips there,
  // which splits the error between the labels and the fit). Empty: the points as tracked.
  std::function<void(int frame, fusion::TrackedFrame3d* points)> relabel;
  bool IsValid(std::string* error) const;
};

// "images" / "points" (for options parsers); false for anything else.
bool ParsePoseFit(const std::string& name, Pose3dOptions::Fit* fit);
const char* PoseFitName(Pose3dOptions::Fit fit);

// One view's silhouette for the image fit: the person's mask (CV_8UC1, non-zero = person, the
// view's image size) and its bounding box. Null mask: none.
struct PoseViewImage {
  const cv::Mat* mask = nullptr;
  cv::Rect box;
};
struct PoseImages {
  std::array<PoseViewImage, 2> views;  // front, side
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
  // The fit measured against the images, needing no truth (-1: not measured, e.g. no
  // silhouette): per view (front, side) the intersection over union of the projected capsule
  // body with the silhouette, and the mean distance from each label to its extremity on the
  // fitted body over the views, as a fraction of the height.
  std::array<double, 2> silhouette_iou{-1, -1};
  double label_distance = -1;
  std::array<bool, 2> foot_contact{};  // left, right: standing (from the fitted feet) and held on the floor
  bool heading_from_travel = false;    // the pelvis was turned toward the travel this frame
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
  // The same with the views' silhouettes (the image fit; points.cameras places them).
  Status Push(int frame, const fusion::TrackedFrame3d& points, const PoseImages& images, std::vector<PoseFrame>* ready);
  // Solves whatever is still buffered (a clip shorter than proportion_frames).
  Status Finish(std::vector<PoseFrame>* ready);

  // The skeleton the poses are on: the rig in metres with the fitted proportions (the rig's
  // own until the proportions are fitted).
  const rig::Skeleton& skeleton() const { return skeleton_; }
  const std::vector<rig::JointLimits>& limits() const { return rig_.limits; }
  const BodyProportions& proportions() const { return proportions_; }
  // Role -> joint on skeleton().
  const rig::ResolvedBoneMap& roles() const { return roles_; }
  // The capsule body on skeleton() (the quality measures and the overlay draw it).
  const ik::BodyModel& body() const { return body_; }
  // A fusion camera as an affine camera of the world in metres.
  ik::AffineCamera Camera(const fusion::ViewCamera& camera) const;

 private:
  Pose3dRunner() = default;
  void BuildSkeleton();
  std::vector<float> Confidence(const fusion::TrackedFrame3d& points) const;
  std::vector<ik::Target> Targets(const fusion::TrackedFrame3d& points) const;
  struct Fields {
    std::array<ik::SilhouetteField, 2> view;
    std::array<bool, 2> valid{};
    std::array<float, 2> bottom_px{};  // the silhouette's last row
    std::array<int, 2> image_rows{};   // the view's image height, pixels
  };
  Status SolveFrame(int frame, const fusion::TrackedFrame3d& points, const Fields* fields, PoseFrame* out);
  Status SolveImages(const fusion::TrackedFrame3d& points, const Fields* fields, PoseFrame* out);
  void ContactTargets(const fusion::TrackedFrame3d& points, const Fields* fields, ik::FitProblem* problem, PoseFrame* out);
  void PushSoles();
  void Measure(const fusion::TrackedFrame3d& points, const Fields& fields, PoseFrame* out);
  void BuildField(const PoseViewImage& image, Fields* fields, int view) const;
  Status FitProportions();

  rig::RigDefinition rig_;  // fractions of height
  Pose3dOptions options_;
  rig::ResolvedBoneMap roles_{};
  BodyProportions proportions_;
  rig::Skeleton skeleton_;  // metres, scaled
  std::optional<ik::Solver> solver_;
  std::optional<ik::BodyFitter> fitter_;
  ik::BodyModel body_;
  rig::Pose warm_;
  bool fitted_ = false;
  struct Buffered {
    int frame;
    fusion::TrackedFrame3d points;
    std::optional<Fields> fields;
  };
  std::vector<Buffered> buffered_;
  std::vector<int> limb_of_joint_;  // label whose extremity places the joint; -1: the trunk

  // The image fit's state across frames.
  std::optional<ik::TravelHeading> heading_;     // the facing wish from the travel
  double first_px_per_height_ = 0;               // one camera: the first frame's scale
  std::array<std::optional<ik::FootContact>, 2> contacts_;  // left, right
  std::array<bool, 2> heel_low_{};                          // the heel was on the floor in the last fit
  std::array<std::array<std::optional<Eigen::Vector2d>, 2>, 2> label_feet_;  // per foot, per view: last frame's label
  std::array<Eigen::Vector3d, 2> sole_local_heel_{}, sole_local_toe_{};  // in the ankle's and toe's frames
  mutable std::vector<ik::ProjectedCapsule> projected_;
  mutable std::vector<uint8_t> scratch_;
  mutable cv::Mat field_mask_, field_in_, field_out_;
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
