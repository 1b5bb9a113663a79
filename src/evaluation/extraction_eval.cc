#include "geomocap/evaluation/extraction_eval.h"

#include "geomocap/media/image_sequence.h"

namespace geomocap::pipeline {

StatusOr<ExtractionEvalResult> EvaluateExtraction(const std::filesystem::path& view_dir,
                                                  const features::ExtractionOptions& extraction,
                                                  const eval::EvalOptions& scoring) {
  GEOMOCAP_ASSIGN_OR_RETURN(auto files, media::ListImageFiles((view_dir / "masks").string()));
  media::MaskSequence masks(std::move(files));
  features::Extractor extractor(extraction);
  GEOMOCAP_RETURN_IF_ERROR(extractor.Validate());
  ExtractionEvalResult result;
  result.candidates.reserve(masks.size());
  cv::Mat mask;
  features::Candidates c;
  double total_ms = 0;
  for (size_t i = 0; i < masks.size(); ++i) {
    GEOMOCAP_RETURN_IF_ERROR(masks.Read(i, &mask));
    GEOMOCAP_RETURN_IF_ERROR(extractor.Run(mask, &c).WithContext("mask '" + masks.path(i).string() + "': "));
    total_ms += c.timings.total_ms;
    result.candidates.push_back(c.ToFrameCandidates(static_cast<int>(i)));
  }
  result.extraction_ms_per_frame = masks.size() > 0 ? total_ms / static_cast<double>(masks.size()) : 0;
  GEOMOCAP_ASSIGN_OR_RETURN(result.report,
                            eval::EvaluateCandidates(view_dir, result.candidates, scoring, (view_dir / "masks").string()));
  return result;
}

std::vector<std::string> RenderedViews(const std::filesystem::path& sequence_dir) {
  std::vector<std::string> views;
  std::error_code ec;
  for (const char* v : {"front", "side"}) {
    if (std::filesystem::is_regular_file(sequence_dir / v / "truth.json", ec)) views.emplace_back(v);
  }
  return views;
}

}  // namespace geomocap::pipeline
