#include "geomocap/evaluation/track_eval.h"

#include <chrono>

#include "geomocap/eval/track_csv.h"
#include "geomocap/media/image_sequence.h"

namespace geomocap::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

}  // namespace

StatusOr<TrackEvalResult> EvaluateTracking(const std::filesystem::path& view_dir, const TrackLabelOptions& options,
                                           const eval::EvalOptions& scoring) {
  GEOMOCAP_ASSIGN_OR_RETURN(auto files, media::ListImageFiles((view_dir / "masks").string()));
  media::MaskSequence masks(std::move(files));
  TrackLabeller labeller(options);
  GEOMOCAP_RETURN_IF_ERROR(labeller.Validate());
  TrackEvalResult result;
  result.track_csv = std::string(label::kBayesTrackCsvHeader) + "\n";
  cv::Mat mask;
  double extraction_ms = 0, measure_ms = 0, tracker_ms = 0;
  std::vector<label::TrackedFrame> frames(masks.size());
  std::vector<label::BayesObservation> observations;
  if (options.sequence) observations.reserve(masks.size());
  for (size_t i = 0; i < masks.size(); ++i) {
    GEOMOCAP_RETURN_IF_ERROR(masks.Read(i, &mask));
    const Status s = options.sequence ? labeller.Observe(mask, static_cast<int>(i)) : labeller.Run(mask, static_cast<int>(i), &frames[i]);
    GEOMOCAP_RETURN_IF_ERROR(s.WithContext("mask '" + masks.path(i).string() + "': "));
    extraction_ms += labeller.extraction_ms();
    measure_ms += labeller.measure_ms();
    tracker_ms += labeller.tracker_ms();
    if (options.sequence) observations.push_back(labeller.observation());
    FrameCandidates seen;
    seen.frame = static_cast<int>(i);
    seen.candidates = labeller.observation().candidates;
    result.candidates.push_back(std::move(seen));
  }
  if (options.sequence) {
    label::SequenceOptions so = options.sequence_options;
    so.profile = options.tracker.profile;
    const auto t0 = Clock::now();
    GEOMOCAP_RETURN_IF_ERROR(label::LabelSequence(observations, so, &frames));
    tracker_ms += Ms(t0, Clock::now());
  }
  for (const label::TrackedFrame& frame : frames) {
    for (const label::TrackedLabel& l : frame.labels) {
      result.detected += l.state == label::LabelState::kDetected ? 1 : 0;
      result.tracked += l.state == label::LabelState::kTracked ? 1 : 0;
      result.inferred += l.state == label::LabelState::kInferred ? 1 : 0;
    }
    label::AppendTrackRows(frame, &result.track_csv);
  }
  const double n = static_cast<double>(masks.size());
  result.extraction_ms_per_frame = n > 0 ? extraction_ms / n : 0;
  result.measure_ms_per_frame = n > 0 ? measure_ms / n : 0;
  result.tracker_ms_per_frame = n > 0 ? tracker_ms / n : 0;
  eval::EvalOptions s = scoring;
  for (int k = 0; k < label::kNumClasses; ++k) {
    if (!options.tracker.profile.classes[static_cast<size_t>(k)].enabled) s.scored[static_cast<size_t>(k)] = false;
  }
  GEOMOCAP_ASSIGN_OR_RETURN(eval::Track track, eval::ParseTrackCsv(result.track_csv, (view_dir / "track.csv").string()));
  GEOMOCAP_ASSIGN_OR_RETURN(result.report, eval::EvaluateTrackWithOracle(view_dir, track, result.candidates, s,
                                                                        "the candidates of " + (view_dir / "masks").string()));
  return result;
}

}  // namespace geomocap::pipeline
