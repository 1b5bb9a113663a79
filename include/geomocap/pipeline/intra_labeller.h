// Intra-image labelling (thesis 2.4) wired end to end: mask -> crucial points (features,
// adaptive H) -> robust skeleton, maps and torso axis (features/skeleton.h) -> classification
// (label/intra.h). Used by `geomocap label`; scored by evaluation/intra_eval.h (`batch eval
// --stage intra`).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/intra_features.h"
#include "geomocap/core/status.h"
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

}  // namespace geomocap::pipeline
