// The Markdown tables `geomocap batch eval` prints and writes (--summary), one per stage: a row
// per rendered view, then the mean of each column per group (clean views, noisy views, all;
// a NaN cell, such as a profile's unlabelled feet, left out of its mean, frames summed).
#pragma once

#include <string>
#include <vector>

#include "geomocap/eval/metric.h"
#include "geomocap/evaluation/track_eval.h"
#include "geomocap/features/extractor.h"

namespace geomocap::pipeline {

// What the tables' captions state: the options the rows were measured with.
struct BatchTableSettings {
  features::ExtractionMode mode = features::ExtractionMode::kCandidates;  // extraction table
  float h_fraction = features::ExtractionOptions{}.h_fraction;            // H, x silhouette height
  double tolerance_px = eval::EvalOptions{}.tolerance_px;                 // region tolerance, pixels
  // Tracking table.
  int hold_frames = label::TrackerOptions{}.hold_frames;
  bool joined_feet = true;
  bool swap_repair = true;
  bool smooth = false;    // One Euro on the tracked points
  bool sequence = false;  // the sequence labeller (label/sequence.h) instead of the frame-by-frame tracker
};

// One rendered view's extraction score.
struct ExtractionTableRow {
  std::string sequence;
  std::string view;
  eval::CandidateReport report;
  double ms_per_frame = 0;
  bool noisy = false;  // the sequence has segmentation noise models
};

// --stage intra: the intra-image labeller (thesis 2.4) on every view, scored with the thesis's
// metric (eval::EvaluateTrack); one row per view, error rates per label like Table 2.3.
struct IntraTableRow {
  std::string sequence;
  std::string view;
  eval::EvalReport report;
  double mean_reliability = 0;
  double extraction_ms = 0;
  double skeleton_ms = 0;
  bool noisy = false;
};

// --stage track: the Bayesian tracker (thesis Chapter 3) with each sequence's profile.
struct TrackTableRow {
  std::string sequence;
  std::string view;
  std::string profile;
  eval::EvalReport report;
  TrackEvalResult timing;  // without the track text and candidates
  bool noisy = false;
};

// Extraction: per view the share of visible extremities reached by a candidate inside their
// region (%), per label and in all, candidates outside regions, candidates per frame, the
// oracle's error rate and the time per frame.
std::string ExtractionSummaryMarkdown(const std::vector<ExtractionTableRow>& rows, const BatchTableSettings& settings);
// Intra-image labelling: per view the error rate per label (thesis Table 2.3), average, oracle,
// loss, swaps, class average, mean RC and the stages' times.
std::string IntraSummaryMarkdown(const std::vector<IntraTableRow>& rows, const BatchTableSettings& settings);
// Tracking (or sequence labelling with settings.sequence): the same columns with the profile,
// and the extraction, measures and tracker times.
std::string TrackSummaryMarkdown(const std::vector<TrackTableRow>& rows, const BatchTableSettings& settings);

}  // namespace geomocap::pipeline
