#include "geomocap/features/extractor.h"

#include <chrono>
#include <cmath>

namespace geomocap::features {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point* last) {
  const auto now = Clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - *last).count();
  *last = now;
  return ms;
}

}  // namespace

bool ExtractionOptions::IsValid(std::string* error) const {
  std::string why;
  if (!geodesic.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  if (!std::isfinite(h_pixels) || h_pixels < 0) {
    if (error) *error = "H must be a finite value >= 0 pixels (0 = use h_fraction)";
    return false;
  }
  if (h_pixels == 0 && !(h_fraction > 0 && h_fraction < 1)) {
    if (error) *error = "h_fraction must be in (0, 1), got " + std::to_string(h_fraction);
    return false;
  }
  if (intra_max_points < 1) {
    if (error) *error = "intra_max_points must be at least 1";
    return false;
  }
  if (!(intra_h_growth > 1.f) || !std::isfinite(intra_h_growth)) {
    if (error) *error = "intra_h_growth must be > 1";
    return false;
  }
  if (intra_max_retries < 0) {
    if (error) *error = "intra_max_retries must be >= 0";
    return false;
  }
  return true;
}

FrameCandidates Candidates::ToFrameCandidates(int frame) const {
  FrameCandidates fc;
  fc.frame = frame;
  if (empty()) return fc;
  fc.centre_of_gravity = ImagePoint{centre.centroid.x, centre.centroid.y};
  fc.silhouette_height = static_cast<float>(silhouette.bounding_box.height);
  fc.candidates.reserve(maxima.size());
  for (const CircularMaximum& m : maxima) {
    const cv::Point& p = contour[static_cast<size_t>(m.index)];
    fc.candidates.push_back(Candidate{ImagePoint{static_cast<float>(p.x), static_cast<float>(p.y)},
                                      m.intensity, m.index});
  }
  return fc;
}

Extractor::Extractor(const ExtractionOptions& options) : options_(options) {}

Status Extractor::Validate() const {
  std::string why;
  if (!options_.IsValid(&why)) return InvalidArgumentError("extraction options: " + why);
  return Status::Ok();
}

Status Extractor::Run(const cv::Mat& mask, Candidates* out) {
  if (mask.empty() || mask.type() != CV_8UC1) {
    return InvalidArgumentError("mask must be a non-empty 8-bit single-channel image");
  }
  const auto start = Clock::now();
  auto last = start;
  out->image_size = mask.size();
  out->contour.clear();
  out->f.clear();
  out->g.clear();
  out->maxima.clear();
  out->h_used = 0;
  out->h_retries = 0;
  out->morphological_iterations = 0;
  out->timings = ExtractionTimings{};
  out->centre = CentreOfGravity{};

  ExtractLargestComponent(mask, &silhouette_context_, &out->silhouette);
  out->timings.components_ms = MsSince(&last);
  if (out->silhouette.empty()) {
    if (options_.keep_distance_map) {
      out->distance.create(mask.size(), CV_32FC1);
      out->distance.setTo(cv::Scalar(kUnreachable));
    }
    out->timings.total_ms = MsSince(&last);
    return Status::Ok();
  }

  out->centre = ComputeCentreOfGravity(out->silhouette);
  out->timings.centre_ms = MsSince(&last);

  const GeodesicOptions& geo = options_.geodesic;
  const bool need_map = geo.method != GeodesicMethod::kSlices || options_.keep_distance_map;
  SliceDistances slices;
  if (need_map) {
    ComputeGeodesicMap(out->silhouette, out->centre.seed, geo, &geodesic_context_, &out->distance);
    out->morphological_iterations = geodesic_context_.morphological_iterations;
  } else {
    slices = ComputeSliceDistances(out->silhouette, out->centre.seed, &geodesic_context_);
    out->distance.release();
  }
  out->timings.geodesic_ms = MsSince(&last);

  TraceOuterContour(mask, out->silhouette, &out->contour);
  out->timings.contour_ms = MsSince(&last);

  out->f.resize(out->contour.size());
  if (need_map) {
    for (size_t i = 0; i < out->contour.size(); ++i) out->f[i] = out->distance.at<float>(out->contour[i]);
  } else {
    for (size_t i = 0; i < out->contour.size(); ++i) out->f[i] = slices.At(out->contour[i].x, out->contour[i].y);
  }
  out->timings.function_ms = MsSince(&last);

  FilterAndFindMaxima(out);
  out->timings.hmaxima_ms = MsSince(&last);
  out->timings.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return Status::Ok();
}

void Extractor::FilterAndFindMaxima(Candidates* out) {
  float h = options_.h_pixels > 0
                ? options_.h_pixels
                : options_.h_fraction * static_cast<float>(out->silhouette.bounding_box.height);
  CircularHMaxima(out->f, h, &out->g, &scratch_, &out->maxima);
  if (options_.mode == ExtractionMode::kIntra) {
    while (static_cast<int>(out->maxima.size()) > options_.intra_max_points &&
           out->h_retries < options_.intra_max_retries) {
      h = std::max(h * options_.intra_h_growth, h + 1.f);
      ++out->h_retries;
      CircularHMaxima(out->f, h, &out->g, &scratch_, &out->maxima);
    }
  }
  out->h_used = h;
}

}  // namespace geomocap::features
