// The extraction stage run on a rendered view and scored against its ground truth (thesis
// 2.3.4): the measurement behind `geomocap batch eval` and docs/ACCURACY.md.
#pragma once

#include <filesystem>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/eval/metric.h"
#include "geomocap/features/extractor.h"

namespace geomocap::pipeline {

struct ExtractionEvalResult {
  eval::CandidateReport report;
  std::vector<FrameCandidates> candidates;  // every frame, in order
  double extraction_ms_per_frame = 0;       // mean Extractor::Run time, milliseconds
};

// Runs `extraction` on <view_dir>/masks/*.png and scores the candidates against
// <view_dir>/truth.json and regions/. Errors name the file.
StatusOr<ExtractionEvalResult> EvaluateExtraction(const std::filesystem::path& view_dir,
                                                  const features::ExtractionOptions& extraction,
                                                  const eval::EvalOptions& scoring);

// The views of a rendered sequence folder that hold a truth.json ("front", "side"), in that
// order.
std::vector<std::string> RenderedViews(const std::filesystem::path& sequence_dir);

}  // namespace geomocap::pipeline
