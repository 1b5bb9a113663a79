#include "geomocap/pipeline/track_labeller.h"

#include <algorithm>
#include <chrono>

#include "geomocap/io/candidates_csv.h"
#include "geomocap/io/measures_csv.h"

namespace geomocap::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

}  // namespace

SilhouetteMeasures MeasureSilhouette(const features::Candidates& c, const features::TorsoAxis& torso) {
  SilhouetteMeasures m;
  const cv::Rect box = c.silhouette.bounding_box;
  m.centre_of_gravity = ImagePoint{c.centre.centroid.x, c.centre.centroid.y};
  m.height = static_cast<float>(box.height);
  m.bottom_y = static_cast<float>(box.y + box.height - 1);
  m.head_limit_y = torso.head_limit_y >= 0 ? static_cast<float>(torso.head_limit_y) : static_cast<float>(box.y);
  m.torso_valid = torso.valid;
  m.torso_angle = static_cast<float>(torso.angle_rad);
  return m;
}

bool SilhouetteMeasurer::Measure(const features::Candidates& c, SilhouetteMeasures* out) {
  torso_ = features::TorsoAxis{};
  if (c.empty()) return false;
  features::Rasterize(c.silhouette, &silhouette_);
  const cv::Rect box = c.silhouette.bounding_box;
  torso_ = features::ComputeTorsoAxis(silhouette_, box, static_cast<double>(box.height), options_, &context_);
  *out = MeasureSilhouette(c, torso_);
  return true;
}

TrackLabeller::TrackLabeller(const TrackLabelOptions& options)
    : options_(options), extractor_(options.extraction), tracker_(options.tracker), measurer_(options.torso) {}

Status TrackLabeller::Validate() const {
  GEOMOCAP_RETURN_IF_ERROR(extractor_.Validate());
  std::string why;
  if (!options_.torso.IsValid(&why)) return InvalidArgumentError("torso options: " + why);
  return tracker_.Validate();
}

Status TrackLabeller::Run(const cv::Mat& mask, int frame, label::TrackedFrame* out) {
  GEOMOCAP_RETURN_IF_ERROR(Observe(mask, frame));
  const auto t1 = Clock::now();
  tracker_.Step(observation_, out);
  tracker_ms_ = Ms(t1, Clock::now());
  return Status::Ok();
}

Status TrackLabeller::Observe(const cv::Mat& mask, int frame) {
  GEOMOCAP_RETURN_IF_ERROR(extractor_.Run(mask, &candidates_));
  const auto t0 = Clock::now();
  observation_.frame = frame;
  observation_.has_silhouette = !candidates_.empty();
  observation_.candidates.clear();
  if (measurer_.Measure(candidates_, &observation_.measures)) {
    for (const features::CircularMaximum& m : candidates_.maxima) {
      const cv::Point& p = candidates_.contour[static_cast<size_t>(m.index)];
      observation_.candidates.push_back(
          Candidate{ImagePoint{static_cast<float>(p.x), static_cast<float>(p.y)}, m.intensity, m.index});
    }
  }
  measure_ms_ = Ms(t0, Clock::now());
  tracker_ms_ = 0;
  return Status::Ok();
}

StatusOr<std::vector<label::BayesObservation>> LoadObservations(const std::filesystem::path& candidates_path,
                                                                const std::filesystem::path& measures_path) {
  GEOMOCAP_ASSIGN_OR_RETURN(std::vector<FrameCandidates> candidates, io::ReadCandidatesCsv(candidates_path));
  GEOMOCAP_ASSIGN_OR_RETURN(std::vector<io::FrameMeasures> measures, io::ReadMeasuresCsv(measures_path));
  int last = -1;
  if (!candidates.empty()) last = std::max(last, candidates.back().frame);
  if (!measures.empty()) last = std::max(last, measures.back().frame);
  std::vector<label::BayesObservation> out(static_cast<size_t>(last + 1));
  for (int f = 0; f <= last; ++f) out[static_cast<size_t>(f)].frame = f;
  for (const io::FrameMeasures& m : measures) {
    label::BayesObservation& o = out[static_cast<size_t>(m.frame)];
    o.has_silhouette = true;
    o.measures = m.measures;
  }
  for (FrameCandidates& c : candidates) {
    label::BayesObservation& o = out[static_cast<size_t>(c.frame)];
    if (!o.has_silhouette) {
      return DataError(measures_path.string() + ": no row for frame " + std::to_string(c.frame) + ", which has candidates in " +
                       candidates_path.string() + " (were both written by the same geomocap features run?)");
    }
    o.candidates = std::move(c.candidates);
  }
  return out;
}

StatusOr<label::TrackingProfile> FindProfile(const std::string& name_or_path, const std::filesystem::path& profiles_dir) {
  const std::filesystem::path direct(name_or_path);
  if (direct.extension() == ".json" || name_or_path.find('/') != std::string::npos) return label::LoadProfileJson(direct);
  const std::filesystem::path file = profiles_dir / (name_or_path + ".json");
  if (!std::filesystem::exists(file)) {
    std::string known;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(profiles_dir, ec)) {
      if (e.path().extension() == ".json") known += (known.empty() ? "" : ", ") + e.path().stem().string();
    }
    return NotFoundError("profile '" + name_or_path + "': no " + file.string() +
                         (known.empty() ? "" : " (profiles there: " + known + ")"));
  }
  return label::LoadProfileJson(file);
}

}  // namespace geomocap::pipeline
