// The intra-image labeller (pipeline/intra_labeller.h) scored on a rendered view: the thesis's
// error metric with the oracle on the same crucial points (`geomocap batch eval --stage intra`).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/eval/metric.h"
#include "geomocap/pipeline/intra_labeller.h"

namespace geomocap::pipeline {

struct IntraEvalResult {
  eval::EvalReport report;           // with the oracle on `candidates` (eval/oracle.h)
  std::string track_csv;             // label::kTrackCsvHeader and every frame's rows
  std::vector<FrameCandidates> candidates;  // the crucial points the labeller classified, every frame
  double extraction_ms_per_frame = 0;
  double skeleton_ms_per_frame = 0;  // skeleton + pruning + maps + torso
  double mean_reliability = 0;       // eq 4.1 over frames with a silhouette
};

// Labels <view_dir>/masks/*.png and scores the track against <view_dir>/truth.json and
// regions/ with the oracle on the same crucial points (eval::EvaluateTrackWithOracle). Errors
// name the file.
StatusOr<IntraEvalResult> EvaluateIntraLabelling(const std::filesystem::path& view_dir, const IntraLabelOptions& options,
                                                 const eval::EvalOptions& scoring);

}  // namespace geomocap::pipeline
