#include "geomocap/pipeline/intra_labeller.h"


namespace geomocap::pipeline {

IntraLabeller::IntraLabeller(const IntraLabelOptions& options)
    : options_(options), extractor_(options.extraction), analyzer_(options.skeleton) {}

Status IntraLabeller::Validate() const {
  GEOMOCAP_RETURN_IF_ERROR(extractor_.Validate());
  GEOMOCAP_RETURN_IF_ERROR(analyzer_.Validate());
  std::string why;
  if (!options_.intra.IsValid(&why)) return InvalidArgumentError("intra options: " + why);
  return Status::Ok();
}

Status IntraLabeller::Run(const cv::Mat& mask, int frame, label::LabelledFrame* out) {
  GEOMOCAP_RETURN_IF_ERROR(extractor_.Run(mask, &candidates_));
  analyzer_.Run(candidates_, frame, &skeleton_, &features_, options_.intra.max_points);
  label::LabelIntra(features_, options_.intra, out);
  return Status::Ok();
}

}  // namespace geomocap::pipeline
