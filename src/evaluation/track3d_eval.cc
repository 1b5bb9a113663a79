#include "geomocap/evaluation/track3d_eval.h"

#include <algorithm>

#include "geomocap/eval/ground_truth.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/pipeline/truth_roles.h"

namespace geomocap::pipeline {

StatusOr<Track3dEvalResult> EvaluateTrack3d(const std::filesystem::path& front_view, const std::filesystem::path& side_view,
                                            const Track3dOptions& options, double height_m) {
  if (!(height_m > 0)) return InvalidArgumentError("the subject's height must be positive");
  GEOMOCAP_ASSIGN_OR_RETURN(const eval::GroundTruth truth, eval::ReadTruthJson(front_view));
  GEOMOCAP_ASSIGN_OR_RETURN(const std::vector<int> index, TruthRoleIndices(truth, kExtremityRoles, front_view));
  GEOMOCAP_ASSIGN_OR_RETURN(auto front_files, media::ListImageFiles((front_view / "masks").string()));
  GEOMOCAP_ASSIGN_OR_RETURN(auto side_files, media::ListImageFiles((side_view / "masks").string()));
  media::MaskSequence front(std::move(front_files)), side(std::move(side_files));
  if (front.size() != side.size()) return DataError("the views differ in length: " + std::to_string(front.size()) + " and " + std::to_string(side.size()) + " masks");
  Track3dRunner runner(options);
  GEOMOCAP_RETURN_IF_ERROR(runner.Validate());
  Track3dEvalResult result;
  std::vector<double> errors[fusion::kNumLabels];
  cv::Mat fm, sm;
  fusion::TrackedFrame3d points;
  for (size_t i = 0; i < front.size() && i < truth.frames.size(); ++i) {
    GEOMOCAP_RETURN_IF_ERROR(front.Read(i, &fm));
    GEOMOCAP_RETURN_IF_ERROR(side.Read(i, &sm));
    GEOMOCAP_RETURN_IF_ERROR(runner.Run(fm, sm, static_cast<int>(i), &points));
    ++result.frames;
    result.key_frames += points.key_frame ? 1 : 0;
    const std::vector<std::array<double, 3>>& j3 = truth.frames[i].roles_3d;
    if (j3.size() != truth.role_names.size()) continue;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    int n = 0;
    Eigen::Vector3d truth_at[fusion::kNumLabels];
    for (int k = 0; k < fusion::kNumLabels; ++k) {
      const std::array<double, 3>& t = j3[static_cast<size_t>(index[static_cast<size_t>(k)])];
      truth_at[k] = Eigen::Vector3d(t[0], t[1], t[2]);
      const auto& p = points.points[static_cast<size_t>(k)];
      if (!p) continue;
      offset += height_m * p->position - truth_at[k];
      ++n;
      result.both += p->source == fusion::Source::kBothViews ? 1 : 0;
      result.one_view += p->source == fusion::Source::kFrontOnly || p->source == fusion::Source::kSideOnly ? 1 : 0;
      result.held += p->source == fusion::Source::kHeld ? 1 : 0;
    }
    if (n == 0) continue;
    offset /= n;
    for (int k = 0; k < fusion::kNumLabels; ++k) {
      const auto& p = points.points[static_cast<size_t>(k)];
      if (p) errors[k].push_back(100 * (height_m * p->position - offset - truth_at[k]).norm());
    }
  }
  for (int k = 0; k < fusion::kNumLabels; ++k) {
    Track3dLabelError row;
    row.label = eval::kLabelNames[static_cast<size_t>(k)];
    std::vector<double>& e = errors[k];
    row.samples = static_cast<long>(e.size());
    if (!e.empty()) {
      std::sort(e.begin(), e.end());
      row.median_cm = e[e.size() / 2];
      row.p90_cm = e[static_cast<size_t>(0.9 * static_cast<double>(e.size() - 1) + 0.5)];
    }
    result.rows.push_back(row);
  }
  return result;
}

}  // namespace geomocap::pipeline
