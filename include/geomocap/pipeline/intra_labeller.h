// Intra-image labelling (thesis 2.4) wired end to end: mask -> crucial points (features,
// adaptive H) -> robust skeleton, maps and torso axis (features/skeleton.h) -> classification
// (label/intra.h). Used by `geomocap label` and scored by `geomocap batch eval --stage intra`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/intra_features.h"
#include "geomocap/core/status.h"
#include "geomocap/eval/metric.h"
#include "geomocap/features/extractor.h"
#include "geomocap/features/skeleton.h"
#include "geomocap/label/intra.h"

namespace geomocap::pipeline {

struct IntraLabelOptions {
  // Extraction in intra mode: H raised until at most five maxima remain (thesis 2.3.3).
  features::ExtractionOptions extraction = [] {
    features::ExtractionOptions o;
    o.mode = features::ExtractionMode::kIntra;
    return o;
  }();
  features::SkeletonOptions skeleton;
  label::IntraOptions intra;
};

// One frame at a time; owns every stage's buffers (one per thread).
class IntraLabeller {
 public:
  explicit IntraLabeller(const IntraLabelOptions& options);
  Status Validate() const;
  // `mask` CV_8UC1, non-zero = person. An empty mask gives a frame without labels.
  Status Run(const cv::Mat& mask, int frame, label::LabelledFrame* out);

  const features::Candidates& candidates() const { return candidates_; }
  const features::SkeletonResult& skeleton() const { return skeleton_; }
  const IntraFeatures& features() const { return features_; }
  double extraction_ms() const { return candidates_.timings.total_ms; }
  double skeleton_ms() const { return skeleton_.timings.total_ms; }

 private:
  IntraLabelOptions options_;
  features::Extractor extractor_;
  features::SkeletonAnalyzer analyzer_;
  features::Candidates candidates_;
  features::SkeletonResult skeleton_;
  IntraFeatures features_;
};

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
