// The Bayesian tracker (pipeline/track_labeller.h) scored on a rendered view: the thesis's error
// metric with the oracle on the same candidates (`geomocap batch eval --stage track`).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/eval/metric.h"
#include "geomocap/pipeline/track_labeller.h"

namespace geomocap::pipeline {

struct TrackEvalResult {
  eval::EvalReport report;               // with the oracle on `candidates` (eval/oracle.h)
  std::string track_csv;                 // label::kBayesTrackCsvHeader and every frame's rows
  std::vector<FrameCandidates> candidates;  // what the tracker saw, every frame (io::AppendCandidateRows)
  double extraction_ms_per_frame = 0;
  double measure_ms_per_frame = 0;       // rasterising + torso axis + head limit
  double tracker_ms_per_frame = 0;       // prior maps + tracking + detection (or the sequence labelling)
  long detected = 0, tracked = 0, inferred = 0;  // label states over the sequence
};

// Tracks <view_dir>/masks/*.png and scores the track against <view_dir>/truth.json and
// regions/ with the oracle on the same candidates (eval::EvaluateTrackWithOracle); labels
// whose class the profile disables are not scored.
StatusOr<TrackEvalResult> EvaluateTracking(const std::filesystem::path& view_dir, const TrackLabelOptions& options,
                                           const eval::EvalOptions& scoring);

}  // namespace geomocap::pipeline
