#include "geomocap/evaluation/intra_eval.h"

#include "geomocap/eval/track_csv.h"
#include "geomocap/media/image_sequence.h"

namespace geomocap::pipeline {

StatusOr<IntraEvalResult> EvaluateIntraLabelling(const std::filesystem::path& view_dir, const IntraLabelOptions& options,
                                                 const eval::EvalOptions& scoring) {
  GEOMOCAP_ASSIGN_OR_RETURN(auto files, media::ListImageFiles((view_dir / "masks").string()));
  media::MaskSequence masks(std::move(files));
  IntraLabeller labeller(options);
  GEOMOCAP_RETURN_IF_ERROR(labeller.Validate());
  IntraEvalResult result;
  result.track_csv = std::string(label::kTrackCsvHeader) + "\n";
  cv::Mat mask;
  label::LabelledFrame frame;
  double extraction_ms = 0, skeleton_ms = 0, reliability = 0;
  long with_silhouette = 0;
  for (size_t i = 0; i < masks.size(); ++i) {
    GEOMOCAP_RETURN_IF_ERROR(masks.Read(i, &mask));
    GEOMOCAP_RETURN_IF_ERROR(
        labeller.Run(mask, static_cast<int>(i), &frame).WithContext("mask '" + masks.path(i).string() + "': "));
    extraction_ms += labeller.extraction_ms();
    skeleton_ms += labeller.skeleton_ms();
    if (!labeller.candidates().empty()) {
      reliability += frame.reliability;
      ++with_silhouette;
    }
    label::AppendTrackRows(frame, &result.track_csv);
    FrameCandidates seen;
    seen.frame = static_cast<int>(i);
    seen.candidates = labeller.features().points;
    result.candidates.push_back(std::move(seen));
  }
  const double n = static_cast<double>(masks.size());
  result.extraction_ms_per_frame = n > 0 ? extraction_ms / n : 0;
  result.skeleton_ms_per_frame = n > 0 ? skeleton_ms / n : 0;
  result.mean_reliability = with_silhouette > 0 ? reliability / static_cast<double>(with_silhouette) : 0;
  GEOMOCAP_ASSIGN_OR_RETURN(eval::Track track, eval::ParseTrackCsv(result.track_csv, (view_dir / "track.csv").string()));
  GEOMOCAP_ASSIGN_OR_RETURN(result.report, eval::EvaluateTrackWithOracle(view_dir, track, result.candidates, scoring,
                                                                        "the candidates of " + (view_dir / "masks").string()));
  return result;
}

}  // namespace geomocap::pipeline
