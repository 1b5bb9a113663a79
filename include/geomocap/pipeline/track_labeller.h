// The Bayesian tracker (thesis Chapter 3) wired end to end: mask -> crucial-point candidates
// (features, fixed H, every maximum) -> silhouette measures for the prior maps (CoG, height,
// head height limit, lowest row, torso axis: features/torso.h) -> label::BayesTracker. Used by
// `geomocap track` and `capture`; scored by evaluation/track_eval.h (`batch eval --stage track`).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"
#include "geomocap/features/extractor.h"
#include "geomocap/features/torso.h"
#include "geomocap/label/bayes.h"
#include "geomocap/label/sequence.h"

namespace geomocap::pipeline {

struct TrackLabelOptions {
  features::ExtractionOptions extraction;  // candidates mode (every maximum, thesis 3.1)
  // The prior maps' torso axis and head height limit on cells of up to 2 x 2 pixels: the
  // benchmark suite's error rates equal the exact ones, and the pipeline is 1.5x faster; 4 x 4
  // was 2x faster but cost 20 points on one noisy sequence (docs/PERFORMANCE.md).
  features::TorsoOptions torso = [] {
    features::TorsoOptions o;
    o.cell_px = 2;
    return o;
  }();
  label::TrackerOptions tracker;
  // Label the whole sequence at once (label/sequence.h) instead of frame by frame (the thesis's
  // tracker, as live capture must). Off by default: on the benchmark suites it wins on crossing
  // hands, turns and some hard views but loses more elsewhere (docs/ACCURACY.md). The profile is
  // tracker.profile's in both cases.
  bool sequence = false;
  label::SequenceOptions sequence_options;
};

// The silhouette measures the prior maps need, from an extraction and its torso axis.
SilhouetteMeasures MeasureSilhouette(const features::Candidates& candidates, const features::TorsoAxis& torso);

// Rasterises the kept silhouette and measures it; owns the buffers (one per thread).
class SilhouetteMeasurer {
 public:
  explicit SilhouetteMeasurer(const features::TorsoOptions& options) : options_(options) {}
  // False (and `out` untouched) when `candidates` has no silhouette.
  bool Measure(const features::Candidates& candidates, SilhouetteMeasures* out);
  const cv::Mat& silhouette() const { return silhouette_; }
  const features::TorsoAxis& torso() const { return torso_; }

 private:
  features::TorsoOptions options_;
  features::TorsoContext context_;
  features::TorsoAxis torso_;
  cv::Mat silhouette_;
};

// One frame at a time, in order; owns every stage's buffers and the tracker's state.
class TrackLabeller {
 public:
  explicit TrackLabeller(const TrackLabelOptions& options);
  Status Validate() const;
  // `mask` CV_8UC1, non-zero = person. An empty mask gives a frame without detections.
  Status Run(const cv::Mat& mask, int frame, label::TrackedFrame* out);
  // The candidates and measures of one frame (observation()), without the tracker: the input
  // of sequence labelling, or of drawing a frame again.
  Status Observe(const cv::Mat& mask, int frame);

  const features::Candidates& candidates() const { return candidates_; }
  const label::BayesObservation& observation() const { return observation_; }
  const label::PriorMaps& maps() const { return tracker_.maps(); }
  const features::TorsoAxis& torso() const { return measurer_.torso(); }
  const cv::Mat& silhouette() const { return measurer_.silhouette(); }
  double extraction_ms() const { return candidates_.timings.total_ms; }
  double measure_ms() const { return measure_ms_; }
  double tracker_ms() const { return tracker_ms_; }

 private:
  TrackLabelOptions options_;
  features::Extractor extractor_;
  label::BayesTracker tracker_;
  features::Candidates candidates_;
  SilhouetteMeasurer measurer_;
  label::BayesObservation observation_;
  double measure_ms_ = 0;
  double tracker_ms_ = 0;
};

// The tracker's input from files: a candidate dump (io/candidates_csv.h) and its measures
// (io/measures_csv.h, `geomocap features --measures`). One observation per frame from 0 to the
// last frame either file names; a frame with candidates but no measures row is an error.
StatusOr<std::vector<label::BayesObservation>> LoadObservations(const std::filesystem::path& candidates,
                                                                const std::filesystem::path& measures);

// Finds a profile by name in `profiles_dir` (<name>.json) or reads a path to a file.
StatusOr<label::TrackingProfile> FindProfile(const std::string& name_or_path, const std::filesystem::path& profiles_dir);

}  // namespace geomocap::pipeline
