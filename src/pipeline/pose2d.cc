#include "geomocap/pipeline/pose2d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geomocap/eval/ground_truth.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/core/percentile.h"

namespace geomocap::pipeline {
namespace {

const char* const kMiddleNames[ik::kNumLimbs] = {"left_elbow", "right_elbow", "left_knee", "right_knee"};
const char* const kAnchorNames[ik::kNumLimbs] = {"left_shoulder", "right_shoulder", "left_hip", "right_hip"};
const char* const kTipNames[ik::kNumLimbs] = {"left_hand", "right_hand", "left_foot", "right_foot"};


}  // namespace

StatusOr<ik::PlanarBody> LoadPlanarBody(const std::filesystem::path& rig_path, const std::filesystem::path& map_path,
                                        const std::filesystem::path& limits_path) {
  GEOMOCAP_ASSIGN_OR_RETURN(const rig::RigDefinition rig, rig::LoadRigJson(rig_path));
  GEOMOCAP_ASSIGN_OR_RETURN(const rig::BoneMap map, rig::LoadBoneMapJson(map_path));
  GEOMOCAP_ASSIGN_OR_RETURN(const ik::PlanarLimits limits, ik::LoadPlanarLimits(limits_path));
  return ik::PlanarBodyFromRig(rig, map, limits);
}

ik::PlanarFrame ToPlanarFrame(const label::BayesObservation& observation, const label::TrackedFrame& labels) {
  ik::PlanarFrame input;
  input.measures = observation.measures;
  for (int k = 0; k < label::kNumClasses; ++k) {
    const label::TrackedLabel& l = labels.labels[static_cast<size_t>(k)];
    if (l.state != label::LabelState::kNone) input.points[static_cast<size_t>(k)] = Eigen::Vector2d(l.position.x, l.position.y);
  }
  return input;
}

Pose2dRunner::Pose2dRunner(const Pose2dOptions& options) : labeller_(options.track), fitter_(options.body, options.height_frames) {}

StatusOr<bool> Pose2dRunner::Run(const cv::Mat& mask, int frame, const std::array<std::optional<Eigen::Vector2d>, 5>* points,
                                 ik::PlanarBodyPose* pose) {
  GEOMOCAP_RETURN_IF_ERROR(labeller_.Run(mask, frame, &labels_));
  const label::BayesObservation& obs = labeller_.observation();
  if (!obs.has_silhouette) return false;
  ik::PlanarFrame input = ToPlanarFrame(obs, labels_);
  if (points != nullptr) input.points = *points;
  GEOMOCAP_RETURN_IF_ERROR(fitter_.Fit(input, frame, pose));
  return true;
}

void AppendPose2dRows(int frame, const ik::PlanarBodyPose& pose, std::string* csv) {
  char line[160];
  auto row = [&](const char* joint, const Eigen::Vector2d& p, bool held) {
    std::snprintf(line, sizeof line, "%d,%s,%.2f,%.2f,%d\n", frame, joint, p.x(), p.y(), held ? 1 : 0);
    csv->append(line);
  };
  row("hips", pose.hips, false);
  row("neck", pose.neck, false);
  row("head_top", pose.head_top, false);
  for (int k = 0; k < ik::kNumLimbs; ++k) {
    const ik::PlanarLimbState& s = pose.limbs[static_cast<size_t>(k)];
    row(kAnchorNames[k], s.anchor, false);
    row(kMiddleNames[k], s.middle, s.held);
    row(kTipNames[k], s.tip, s.held);
  }
}

StatusOr<Pose2dEvalResult> EvaluatePose2d(const std::filesystem::path& view_dir, const Pose2dOptions& options, Pose2dInput input,
                                          const rig::BoneMap& truth_map) {
  GEOMOCAP_ASSIGN_OR_RETURN(const eval::GroundTruth truth, eval::ReadTruthJson(view_dir));
  if (truth.joint_names.empty()) return DataError("'" + (view_dir / "truth.json").string() + "': no joint_names / joints_2d to compare with");
  // The truth's joints for each role, through the bone map.
  auto find = [&](rig::BoneRole role) -> int {
    for (const rig::BonePoint& p : truth_map.roles[static_cast<size_t>(role)]) {
      if (p.end_site) continue;  // truth.json has joint origins only
      const auto it = std::find(truth.joint_names.begin(), truth.joint_names.end(), p.joint);
      if (it != truth.joint_names.end()) return static_cast<int>(it - truth.joint_names.begin());
    }
    return -1;
  };
  using R = rig::BoneRole;
  const R anchors[ik::kNumLimbs] = {R::kLeftShoulder, R::kRightShoulder, R::kLeftHip, R::kRightHip};
  const R middles[ik::kNumLimbs] = {R::kLeftElbow, R::kRightElbow, R::kLeftKnee, R::kRightKnee};
  int anchor_index[ik::kNumLimbs], middle_index[ik::kNumLimbs];
  for (int k = 0; k < ik::kNumLimbs; ++k) {
    anchor_index[k] = find(anchors[k]);
    middle_index[k] = find(middles[k]);
    if (anchor_index[k] < 0 || middle_index[k] < 0) {
      return NotFoundError("'" + (view_dir / "truth.json").string() + "': the bone map '" + truth_map.name + "' finds no " +
                           rig::BoneRoleName(anchor_index[k] < 0 ? anchors[k] : middles[k]) + " among its joints");
    }
  }

  GEOMOCAP_ASSIGN_OR_RETURN(auto files, media::ListImageFiles((view_dir / "masks").string()));
  media::MaskSequence masks(std::move(files));
  Pose2dRunner runner(options);
  GEOMOCAP_RETURN_IF_ERROR(runner.Validate());
  Pose2dEvalResult result;
  // Errors in pixels, turned into % of the height at the end (the scale settles after the
  // first frames).
  std::vector<double> errors[4];  // shoulders/hips, elbows, knees, tips
  cv::Mat mask;
  ik::PlanarBodyPose pose;
  for (size_t i = 0; i < masks.size() && i < truth.frames.size(); ++i) {
    const eval::TruthFrame& tf = truth.frames[i];
    if (tf.joints_2d.size() != truth.joint_names.size()) continue;
    GEOMOCAP_RETURN_IF_ERROR(masks.Read(i, &mask));
    std::array<std::optional<Eigen::Vector2d>, 5> points;
    for (int k = 0; k < 5; ++k) {
      if (tf.visible[static_cast<size_t>(k)]) points[static_cast<size_t>(k)] = Eigen::Vector2d(tf.tips[static_cast<size_t>(k)].x, tf.tips[static_cast<size_t>(k)].y);
    }
    const StatusOr<bool> fitted = runner.Run(mask, static_cast<int>(i), input == Pose2dInput::kTruthTips ? &points : nullptr, &pose);
    if (!fitted.ok()) return Status(fitted.status().code(), "mask '" + masks.path(i).string() + "': " + fitted.status().message());
    if (!*fitted) continue;  // an empty mask: nothing to fit
    ++result.frames;
    for (int k = 0; k < ik::kNumLimbs; ++k) {
      const ik::PlanarLimbState& l = pose.limbs[static_cast<size_t>(k)];
      const ImagePoint a = tf.joints_2d[static_cast<size_t>(anchor_index[k])], m = tf.joints_2d[static_cast<size_t>(middle_index[k])];
      errors[0].push_back((l.anchor - Eigen::Vector2d(a.x, a.y)).norm());
      errors[k < 2 ? 1 : 2].push_back((l.middle - Eigen::Vector2d(m.x, m.y)).norm());
      if (tf.visible[static_cast<size_t>(k + 1)]) {
        const ImagePoint t = tf.tips[static_cast<size_t>(k + 1)];
        errors[3].push_back((l.tip - Eigen::Vector2d(t.x, t.y)).norm());
      }
      result.limbs_held += l.held ? 1 : 0;
      const ik::TwoLinkChain& c = options.body.limbs[static_cast<size_t>(k)];
      const bool inside = l.pose.link1 >= c.link1_min - 1e-9 && l.pose.link1 <= c.link1_max + 1e-9 &&
                          l.pose.bend >= c.bend_min - 1e-9 && l.pose.bend <= c.bend_max + 1e-9;
      result.limit_violations += inside ? 0 : 1;
    }
  }
  result.height_px = runner.height_px();
  if (!(result.height_px > 0)) return DataError("'" + view_dir.string() + "': no frame had a silhouette");
  const char* names[4] = {"shoulders and hips", "elbows", "knees", "hand and foot points (visible)"};
  for (int g = 0; g < 4; ++g) {
    Pose2dJointError row;
    row.joint = names[g];
    row.samples = static_cast<long>(errors[g].size());
    row.median_pct = 100 * Percentile(errors[g], 0.5) / result.height_px;
    row.p90_pct = 100 * Percentile(errors[g], 0.9) / result.height_px;
    result.rows.push_back(row);
  }
  return result;
}

}  // namespace geomocap::pipeline
