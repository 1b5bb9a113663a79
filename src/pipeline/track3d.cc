#include "geomocap/pipeline/track3d.h"

#include <algorithm>
#include <cstdio>

#include "geomocap/eval/ground_truth.h"

namespace geomocap::pipeline {

const char* ViewScaleName(Track3dOptions::Scale scale) {
  switch (scale) {
    case Track3dOptions::Scale::kSilhouette: return "silhouette";
    case Track3dOptions::Scale::kStanding: return "standing";
    case Track3dOptions::Scale::kHead: return "head";
  }
  return "head";
}

bool ParseViewScale(const std::string& name, Track3dOptions::Scale* scale) {
  for (const auto s : {Track3dOptions::Scale::kSilhouette, Track3dOptions::Scale::kStanding, Track3dOptions::Scale::kHead}) {
    if (name == ViewScaleName(s)) return *scale = s, true;
  }
  return false;
}

fusion::ViewFrame ToViewFrame(const TrackLabeller& labeller, const label::TrackedFrame& frame) {
  fusion::ViewFrame v;
  const label::BayesObservation& obs = labeller.observation();
  v.has_silhouette = obs.has_silhouette && obs.measures.height > 0;
  if (!v.has_silhouette) return v;
  v.bottom_y = obs.measures.bottom_y;
  v.top_y = obs.measures.bottom_y - obs.measures.height + 1;
  v.centre_x = obs.measures.centre_of_gravity.x;
  v.centre_y = obs.measures.centre_of_gravity.y;
  int placed = 0;
  for (int k = 0; k < label::kNumClasses; ++k) {
    const label::TrackedLabel& l = frame.labels[static_cast<size_t>(k)];
    if (l.state == label::LabelState::kNone) continue;
    v.points.push_back({k, l.position});
    placed += l.state == label::LabelState::kInferred ? 0 : 1;
  }
  v.reliability = 5 + placed;
  // Per row of the silhouette, its leftmost and rightmost pixel: the one-view depth.
  const cv::Mat& sil = labeller.silhouette();
  const int top = static_cast<int>(v.top_y), bottom = static_cast<int>(v.bottom_y);
  v.sections.reserve(static_cast<size_t>(std::max(0, bottom - top + 1)));
  for (int y = top; y <= bottom; ++y) {
    std::array<float, 2> s = {1.f, 0.f};  // empty: right < left
    if (y >= 0 && y < sil.rows) {
      // From each end inward: only the pixels outside the silhouette are visited.
      const uint8_t* row = sil.ptr<uint8_t>(y);
      int x0 = 0, x1 = sil.cols - 1;
      while (x0 < sil.cols && !row[x0]) ++x0;
      while (x1 > x0 && !row[x1]) --x1;
      if (x0 < sil.cols) s = {static_cast<float>(x0), static_cast<float>(x1)};
    }
    v.sections.push_back(s);
  }
  return v;
}

Track3dRunner::Track3dRunner(const Track3dOptions& options)
    : options_(options), front_(options.front), side_(options.side), tracker_(options.tracker) {}

Status Track3dRunner::Validate() const {
  GEOMOCAP_RETURN_IF_ERROR(front_.Validate().WithContext("front view: "));
  GEOMOCAP_RETURN_IF_ERROR(side_.Validate().WithContext("side view: "));
  if (!options_.fusion.IsValid()) return InvalidArgumentError("fusion: y_tolerance must be in (0, 1)");
  if (!options_.tracker.IsValid()) return InvalidArgumentError("3D tracking: max_jump must be positive, hold_frames >= 0");
  if (options_.standing_frames < 0) return InvalidArgumentError("3D tracking: standing_frames must be >= 0");
  return Status::Ok();
}

namespace {

// The height the view is normalised by (Track3dOptions::Scale).
void SetScale(const Track3dOptions& options, const label::TrackedFrame& labels, Track3dRunner::StandingHeight* state,
              fusion::ViewFrame* view) {
  if (!view->has_silhouette) return;
  switch (options.scale) {
    case Track3dOptions::Scale::kSilhouette:
      return;
    case Track3dOptions::Scale::kStanding:
      if (options.standing_frames <= 0) return;
      if (static_cast<int>(state->seen.size()) < options.standing_frames) {
        state->seen.push_back(view->bottom_y - view->top_y);
        std::vector<float> sorted = state->seen;
        std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
        state->px = sorted[sorted.size() / 2];
      }
      break;
    case Track3dOptions::Scale::kHead: {
      const label::TrackedLabel& head = labels.labels[0];
      const bool placed = head.state != label::LabelState::kNone && head.state != label::LabelState::kInferred;
      const float h = view->bottom_y - head.position.y;
      if (placed && h > 0.5f * (view->bottom_y - view->top_y)) state->px = h;  // a head below mid-height is no head
      if (state->px <= 0) state->px = view->bottom_y - view->top_y;
      break;
    }
  }
  view->height_px = state->px;
}

}  // namespace

Status Track3dRunner::Run(const cv::Mat& front_mask, const cv::Mat& side_mask, int frame, fusion::TrackedFrame3d* out) {
  GEOMOCAP_RETURN_IF_ERROR(front_.Run(front_mask, frame, &front_labels_).WithContext("front view: "));
  fusion::ViewFrame f = ToViewFrame(front_, front_labels_), s;
  if (!side_mask.empty()) {
    GEOMOCAP_RETURN_IF_ERROR(side_.Run(side_mask, frame, &side_labels_).WithContext("side view: "));
    s = ToViewFrame(side_, side_labels_);
  }
  SetScale(options_, front_labels_, &front_height_, &f);
  if (!side_mask.empty()) SetScale(options_, side_labels_, &side_height_, &s);
  const std::vector<fusion::Point3d> fused = fusion::FuseViews(f, s, options_.fusion);
  tracker_.Step(fused, fusion::IsKeyFrame(f, s, fused), out);
  out->centre = fusion::FuseCentre(f, s);
  // Root motion: each view's silhouette displacement since its first frame, in its heights;
  // X from the front, depth from the side (its image right is -Z), height the views' mean.
  // A silhouette whose bottom rises has left the floor (a jump); one whose bottom sinks has come
  // closer to a perspective camera, not gone underground: the height is clamped at 0.
  auto travel = [](const fusion::ViewFrame& v, std::optional<std::array<float, 2>>* origin, double* across, double* up) {
    const double h = fusion::NormalisingHeight(v);
    if (!v.has_silhouette || !(h > 0)) return false;
    if (!*origin) *origin = std::array<float, 2>{v.centre_x, v.bottom_y};
    *across = static_cast<double>(v.centre_x - (**origin)[0]) / h;
    *up = std::max(0.0, static_cast<double>((**origin)[1] - v.bottom_y) / h);
    return true;
  };
  double fx = 0, fy = 0, sx = 0, sy = 0;
  const bool has_front = travel(f, &front_origin_, &fx, &fy);
  const bool has_side = !side_mask.empty() && travel(s, &side_origin_, &sx, &sy);
  out->travel = Eigen::Vector3d(has_front ? fx : 0, has_front && has_side ? (fy + sy) / 2 : has_front ? fy : sy, has_side ? -sx : 0);
  // Each view's camera under the same model: x = first centre + h (axis . P), and the floor
  // where this view's travel puts it (its own rise, so that the camera reproduces its image).
  auto camera = [](const fusion::ViewFrame& v, const std::optional<std::array<float, 2>>& origin, double up, bool side) {
    fusion::ViewCamera c;
    c.px_per_height = fusion::NormalisingHeight(v);
    c.origin_x = (*origin)[0];
    c.origin_y = static_cast<double>(v.bottom_y) + up * c.px_per_height;
    c.side = side;
    return c;
  };
  out->cameras = {};
  if (has_front) out->cameras[0] = camera(f, front_origin_, fy, false);
  if (has_side) out->cameras[1] = camera(s, side_origin_, sy, true);
  return Status::Ok();
}

void AppendPoints3dRows(int frame, const fusion::TrackedFrame3d& points, double height_m, std::string* csv) {
  static_assert(fusion::kNumLabels == eval::kNumLabels);
  static const char* const kSources[] = {"both", "front", "side", "held"};
  const double scale = height_m > 0 ? height_m : 1.0;
  char line[160];
  for (int k = 0; k < fusion::kNumLabels; ++k) {
    const auto& p = points.points[static_cast<size_t>(k)];
    if (!p) continue;
    std::snprintf(line, sizeof line, "%d,%s,%.4f,%.4f,%.4f,%s\n", frame, eval::kLabelNames[static_cast<size_t>(k)].data(), scale * p->position.x(), scale * p->position.y(),
                  scale * p->position.z(), kSources[static_cast<int>(p->source)]);
    csv->append(line);
  }
}


}  // namespace geomocap::pipeline
