// Two orthogonal, uncalibrated views fused into 3D crucial points, and their 3D tracking
// (thesis 4.1). Plain data in, plain data out: no images.
//
//   normalisation  per view and frame, y = (silhouette bottom - y) / silhouette height (0 at the
//                  soles, 1 at the head top) and x = (x - silhouette centre) / height: the views'
//                  scales differ, their vertical axis is shared (orthographic assumption)
//   matching       a point of the front view and one of the side view at the same normalised
//                  height (within y_tolerance) are one 3D point: X from the front, depth Z from
//                  the side, Y their mean. Same labels match first; a remaining pair with
//                  different labels takes the label of the view with the higher reliability
//                  coefficient (RC, eq. 4.1)
//   one view only  depth (or X) from the middle of the other view's silhouette section at that
//                  height, flagged
//   tracking       Tracker3d: the optimal assignment (Hungarian, exhaustive for five labels)
//                  of each frame's points to the previous frame's labelled points, a maximum
//                  jump, a hold of the last position for points lost in both views, and key
//                  frames (every point seen in both views with RC 10) that reset the labels
//
// World axes (DESIGN.md): X toward the front image's right (the subject's left), Y up, Z toward
// the front camera; units are the subject's height (multiply by metres for a clip). The side
// camera is on +X, the subject's left, so its image right is -Z.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"

namespace geomocap::fusion {

inline constexpr int kNumLabels = 5;  // head, left hand, right hand, left foot, right foot

struct ViewPoint {
  int label = -1;      // 0..4
  ImagePoint position;  // image pixels, y down
};

struct ViewFrame {
  bool has_silhouette = false;
  float top_y = 0, bottom_y = 0;  // the silhouette's first and last rows
  float centre_x = 0;             // its horizontal reference (the centre of gravity's x)
  float centre_y = 0;             // the centre of gravity's y (image rows)
  // The height normalising this view's coordinates, px; 0: this frame's silhouette height
  // (bottom_y - top_y, the thesis's choice). A standing height fixed for the clip keeps the
  // scale when raised arms or a crouch change the silhouette's height.
  float height_px = 0;
  double reliability = 10;        // RC of this view's labelling in this frame (eq. 4.1, 5..10)
  std::vector<ViewPoint> points;
  // Per image row from top_y: the silhouette's leftmost and rightmost x on that row (for the
  // one-view depth). Empty: the one-view depth is the silhouette centre.
  std::vector<std::array<float, 2>> sections;
};

struct FusionOptions {
  double y_tolerance = 0.06;  // normalised heights: two views' points closer than this match
  bool IsValid() const { return y_tolerance > 0 && y_tolerance < 1; }
};

enum class Source { kBothViews, kFrontOnly, kSideOnly, kHeld };

struct Point3d {
  int label = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // subject heights, DESIGN.md axes
  Source source = Source::kBothViews;
  bool relabelled = false;  // the label came from the other view's (reliability) or the tracker
  // The view points it was fused from, image pixels of each view (front, side): what each
  // camera saw, for a pose fitted in the images. None for the view that did not see it, and
  // none at all for a held point.
  std::array<std::optional<ImagePoint>, 2> image;
};

// One frame's fusion. At most one point per label; labels seen in neither view are absent.
std::vector<Point3d> FuseViews(const ViewFrame& front, const ViewFrame& side, const FusionOptions& options = {});

struct Tracker3dOptions {
  double max_jump = 0.15;  // subject heights per frame: a farther match is no match
  int hold_frames = 5;     // a lost point keeps its last position this long (thesis 4.1.3)
  bool IsValid() const { return max_jump > 0 && hold_frames >= 0; }
};

// image x = origin_x + px_per_height * (axis . P), image y = origin_y - px_per_height * P.y,
// with axis = +X for the front view and -Z for the side view (its image right).
struct ViewCamera {
  double px_per_height = 0;          // image pixels per subject height
  double origin_x = 0, origin_y = 0;  // image pixels of the world origin (the first frame's floor point)
  bool side = false;                 // the side view: its image x follows -Z
  // Image pixels of P (subject heights).
  Eigen::Vector2d Project(const Eigen::Vector3d& p) const {
    return {origin_x + px_per_height * (side ? -p.z() : p.x()), origin_y - px_per_height * p.y()};
  }
};

struct TrackedFrame3d {
  std::array<std::optional<Point3d>, kNumLabels> points;  // by label
  bool key_frame = false;
  // The silhouettes' centre of gravity (X = Z = 0 by the normalisation; Y their mean height),
  // absent without a front silhouette. Set by FuseCentre's callers, not by Tracker3d.
  std::optional<Eigen::Vector3d> centre;
  // How far the silhouettes moved since the first frame, subject heights, DESIGN.md axes (the
  // points above are relative to each frame's silhouette: this is the root motion). Assumes
  // static cameras. Set by the callers that know the views over time, not by Tracker3d.
  Eigen::Vector3d travel = Eigen::Vector3d::Zero();
  // Per view (front, side), how a world point P (subject heights, DESIGN.md axes, travel
  // included) lands on that view's image under the uncalibrated orthographic model the
  // normalisation above implies; absent without a silhouette in that view. Set by the callers
  // that normalise the views (pipeline::Track3dRunner), not by Tracker3d.
  std::array<std::optional<ViewCamera>, 2> cameras;
};

class Tracker3d {
 public:
  explicit Tracker3d(const Tracker3dOptions& options = {}) : options_(options) {}
  // `fused` from FuseViews; `key_frame` when every point came from both views at RC 10.
  void Step(const std::vector<Point3d>& fused, bool key_frame, TrackedFrame3d* out);

 private:
  Tracker3dOptions options_;
  std::array<std::optional<Eigen::Vector3d>, kNumLabels> last_;
  std::array<int, kNumLabels> age_{};  // frames since last seen
};

// The height `view`'s coordinates are divided by, px: height_px, or the silhouette's height.
double NormalisingHeight(const ViewFrame& view);

// The centre of gravity of the views in fused coordinates: (0, height, 0), the height the mean of
// the views that have a silhouette; nullopt when the front view has none.
std::optional<Eigen::Vector3d> FuseCentre(const ViewFrame& front, const ViewFrame& side);

// Whether a frame is a key frame for the tracker: every label in both views, both RC 10.
bool IsKeyFrame(const ViewFrame& front, const ViewFrame& side, const std::vector<Point3d>& fused);

}  // namespace geomocap::fusion
