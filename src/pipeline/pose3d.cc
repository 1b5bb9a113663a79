#include "geomocap/pipeline/pose3d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>

#include "geomocap/eval/ground_truth.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/rig/kinematics.h"
#include "percentile.h"

namespace geomocap::pipeline {
namespace {

using R = rig::BoneRole;

enum Group { kTrunk, kArms, kLegs };

// A foot point this low (subject heights) stands on the floor.
constexpr double kGrounded = 0.03;

// Which proportion scales the segment that ends at a role.
Group GroupOf(R role) {
  switch (role) {
    case R::kLeftElbow: case R::kLeftWrist: case R::kLeftHandTip:
    case R::kRightElbow: case R::kRightWrist: case R::kRightHandTip:
      return kArms;
    case R::kLeftKnee: case R::kLeftAnkle: case R::kLeftToe:
    case R::kRightKnee: case R::kRightAnkle: case R::kRightToe:
      return kLegs;
    default:
      return kTrunk;
  }
}

double Scale(const BodyProportions& p, Group g) { return g == kArms ? p.arms : g == kLegs ? p.legs : p.trunk; }

// World transforms of the rest pose, rig units.
std::vector<Eigen::Isometry3d> RestWorld(const rig::Skeleton& s) {
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  rig::ComputeWorldTransforms(s, rig::RestPose(s), world);
  return world;
}

using rig::RolePosition;


}  // namespace

bool Pose3dOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(height_m > 0.3 && height_m < 3)) return fail("height_m must be in (0.3, 3) metres");
  if (!solver.IsValid(error)) return false;
  for (double w : {both_views_weight, one_view_weight, held_weight, centre_weight}) {
    if (!(w > 0 && std::isfinite(w))) return fail("target weights must be positive");
  }
  if (!(guessed_axis_weight >= 0 && guessed_axis_weight <= 1)) return fail("guessed_axis_weight must be in [0, 1]");
  if (!(centre_height > 0 && centre_height < 1)) return fail("centre_height must be in (0, 1)");
  if (proportion_frames < 0) return fail("proportion_frames must be >= 0");
  if (!(proportion_range >= 0 && proportion_range < 0.5)) return fail("proportion_range must be in [0, 0.5)");
  return true;
}

StatusOr<Pose3dRunner> Pose3dRunner::Create(const rig::RigDefinition& rig, const rig::BoneMap& map, const Pose3dOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError("3D pose options: " + why);
  GEOMOCAP_RETURN_IF_ERROR(rig.skeleton.Validate().WithContext("rig '" + rig.name + "': "));
  if (rig.skeleton.num_joints() > ik::Solver::kMaxJoints) {
    return DataError("rig '" + rig.name + "': " + std::to_string(rig.skeleton.num_joints()) + " joints, more than the " +
                     std::to_string(ik::Solver::kMaxJoints) + " the IK poses (its work per frame grows with the cube of the joints)");
  }
  if (rig.limits.size() != rig.skeleton.joints.size()) return InvalidArgumentError("rig '" + rig.name + "': limits not one per joint");
  Pose3dRunner r;
  r.rig_ = rig;
  if (r.rig_.stiffness.empty()) r.rig_.stiffness.assign(rig.skeleton.joints.size(), 1.0);
  if (r.rig_.stiffness.size() != rig.skeleton.joints.size()) return InvalidArgumentError("rig '" + rig.name + "': stiffness not one per joint");
  r.options_ = options;
  GEOMOCAP_ASSIGN_OR_RETURN(r.roles_, rig::ResolveBoneMap(map, rig.skeleton));
  if (r.roles_[static_cast<size_t>(R::kHips)].joint != 0 || r.roles_[static_cast<size_t>(R::kHips)].end_site) {
    return DataError("bone map '" + map.name + "': hips must be the rig's root joint '" + rig.skeleton.joints[0].name + "'");
  }
  r.fitted_ = options.proportion_frames == 0;
  r.BuildSkeleton();
  // A limb: the joints from its extremity up to, not including, the first joint another
  // extremity also hangs from (the chest for an arm, the hips for a leg).
  const rig::Skeleton& s = rig.skeleton;
  std::vector<int> hangs(s.joints.size(), 0);
  for (int k = 0; k < fusion::kNumLabels; ++k) {
    for (int j = r.roles_[static_cast<size_t>(kExtremityRoles[static_cast<size_t>(k)])].joint; j >= 0; j = s.joints[static_cast<size_t>(j)].parent) {
      ++hangs[static_cast<size_t>(j)];
    }
  }
  r.limb_of_joint_.assign(s.joints.size(), -1);
  for (int k = 0; k < fusion::kNumLabels; ++k) {
    for (int j = r.roles_[static_cast<size_t>(kExtremityRoles[static_cast<size_t>(k)])].joint; j >= 0 && hangs[static_cast<size_t>(j)] == 1;
         j = s.joints[static_cast<size_t>(j)].parent) {
      r.limb_of_joint_[static_cast<size_t>(j)] = k;
    }
  }
  return r;
}

void Pose3dRunner::BuildSkeleton() {
  // Per joint (and End Site), the group of the role its offset ends at; joints the map does
  // not name keep their length.
  const rig::Skeleton& base = rig_.skeleton;
  std::vector<int> joint_group(base.joints.size(), -1), site_group(base.joints.size(), -1);
  for (int r = 0; r < rig::kNumBoneRoles; ++r) {
    const rig::ResolvedBonePoint& p = roles_[static_cast<size_t>(r)];
    if (p.joint <= 0) continue;
    (p.end_site ? site_group : joint_group)[static_cast<size_t>(p.joint)] = GroupOf(static_cast<R>(r));
  }
  skeleton_ = base;
  const double h = options_.height_m;
  for (size_t j = 0; j < base.joints.size(); ++j) {
    rig::Joint& joint = skeleton_.joints[j];
    const double sj = joint_group[j] < 0 ? 1.0 : Scale(proportions_, static_cast<Group>(joint_group[j]));
    joint.rest_offset = base.joints[j].rest_offset * sj * h;
    if (joint.end_site) {
      const double ss = site_group[j] < 0 ? 1.0 : Scale(proportions_, static_cast<Group>(site_group[j]));
      *joint.end_site = *base.joints[j].end_site * ss * h;
    }
  }
  // The root stands where the scaled legs put it: its rest height moves with the hip joints'.
  const std::vector<Eigen::Isometry3d> rest = RestWorld(base);
  const double leg = RolePosition(base, rest, roles_[static_cast<size_t>(R::kLeftHip)]).y();  // hip joint above the floor
  const double pelvis = rest[0].translation().y() - leg;                                       // root above the hip joints
  skeleton_.joints[0].rest_offset.y() = (leg * proportions_.legs + pelvis * proportions_.trunk) * h;
  ik::Solver::Options so = options_.solver;
  if (so.stiffness.empty()) so.stiffness = rig_.stiffness;
  solver_.emplace(skeleton_, rig_.limits, so);
  warm_ = rig::RestPose(skeleton_);
}

std::vector<ik::Target> Pose3dRunner::Targets(const fusion::TrackedFrame3d& points) const {
  std::vector<ik::Target> targets;
  const double h = options_.height_m;
  const Eigen::Vector3d depth_free(1, 1, 0);
  for (int k = 0; k < fusion::kNumLabels; ++k) {
    const std::optional<fusion::Point3d>& p = points.points[static_cast<size_t>(k)];
    if (!p) continue;
    const rig::ResolvedBonePoint& role = roles_[static_cast<size_t>(kExtremityRoles[static_cast<size_t>(k)])];
    ik::Target t{role.joint, role.end_site, h * (p->position + points.travel), options_.both_views_weight};
    const double g = options_.guessed_axis_weight;
    switch (p->source) {
      case fusion::Source::kBothViews: break;
      case fusion::Source::kFrontOnly: t.weight = options_.one_view_weight, t.axis_weights = Eigen::Vector3d(1, 1, g); break;
      case fusion::Source::kSideOnly: t.weight = options_.one_view_weight, t.axis_weights = Eigen::Vector3d(g, 1, 1); break;
      case fusion::Source::kHeld: t.weight = options_.held_weight; break;
    }
    if (options_.one_camera) t.axis_weights = t.axis_weights.cwiseProduct(depth_free);
    targets.push_back(t);
  }
  if (points.centre) {
    // The centre of gravity as a point of the hips' frame at centre_height above the floor in
    // the rest pose.
    const double above_root = options_.centre_height * h - skeleton_.joints[0].rest_offset.y();
    ik::Target c{0, false, h * (*points.centre + points.travel), options_.centre_weight};
    c.local_point = Eigen::Vector3d(0, above_root, 0);
    if (options_.one_camera) c.axis_weights = depth_free;
    targets.push_back(c);
  }
  return targets;
}

std::vector<float> Pose3dRunner::Confidence(const fusion::TrackedFrame3d& points) const {
  std::array<float, fusion::kNumLabels> limb{};
  for (int k = 0; k < fusion::kNumLabels; ++k) {
    const std::optional<fusion::Point3d>& p = points.points[static_cast<size_t>(k)];
    if (!p) continue;
    switch (p->source) {
      case fusion::Source::kBothViews: limb[static_cast<size_t>(k)] = options_.one_camera ? 0.5f : 1.0f; break;
      case fusion::Source::kFrontOnly:
      case fusion::Source::kSideOnly: limb[static_cast<size_t>(k)] = 0.5f; break;
      case fusion::Source::kHeld: limb[static_cast<size_t>(k)] = 0.2f; break;
    }
  }
  const float trunk = !points.centre ? 0.0f : options_.one_camera ? 0.5f : 1.0f;
  std::vector<float> out(limb_of_joint_.size());
  for (size_t j = 0; j < out.size(); ++j) out[j] = limb_of_joint_[j] < 0 ? trunk : limb[static_cast<size_t>(limb_of_joint_[j])];
  return out;
}

Status Pose3dRunner::SolveFrame(int frame, const fusion::TrackedFrame3d& points, PoseFrame* out) {
  const std::vector<ik::Target> targets = Targets(points);
  out->frame = frame;
  out->targets = static_cast<int>(std::count_if(points.points.begin(), points.points.end(), [](const auto& p) { return p.has_value(); }));
  const auto start = std::chrono::steady_clock::now();
  ik::Solver::Summary summary;
  GEOMOCAP_RETURN_IF_ERROR(solver_->Solve(targets, &warm_, &summary).WithContext("frame " + std::to_string(frame) + ": "));
  out->solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  out->pose = warm_;
  out->residual_m = summary.residual;
  out->confidence = Confidence(points);
  return Status::Ok();
}

Status Pose3dRunner::FitProportions() {
  // Solve the buffered frames on the rig's proportions; measure each limb's reach.
  const rig::Skeleton& base = rig_.skeleton;
  const std::vector<Eigen::Isometry3d> rest = RestWorld(base);
  auto at_rest = [&](R role) { return RolePosition(base, rest, roles_[static_cast<size_t>(role)]); };
  // The rig's limbs are straight in the rest pose.
  auto straight = [&](R anchor, R tip) { return (at_rest(tip) - at_rest(anchor)).norm(); };
  // Anchor, tip and label per limb.
  struct Limb {
    R anchor, tip;
    int label;
    Group group;
  };
  const Limb limbs[4] = {{R::kLeftShoulder, R::kLeftHandTip, 1, kArms},
                         {R::kRightShoulder, R::kRightHandTip, 2, kArms},
                         {R::kLeftHip, R::kLeftToe, 3, kLegs},
                         {R::kRightHip, R::kRightToe, 4, kLegs}};
  // Two rounds: a limb too short for its targets pulls its anchor along, so the first round's
  // reach underestimates; the second measures on the first's body.
  for (int round = 0; round < 2; ++round) {
    std::vector<double> ratios[3];
    std::vector<Eigen::Isometry3d> world(skeleton_.joints.size());
    PoseFrame scratch;
    for (const auto& [frame, points] : buffered_) {
      GEOMOCAP_RETURN_IF_ERROR(SolveFrame(frame, points, &scratch));
      rig::ComputeWorldTransforms(skeleton_, scratch.pose, world);
      for (const Limb& l : limbs) {
        const std::optional<fusion::Point3d>& p = points.points[static_cast<size_t>(l.label)];
        // Only points truly seen: a guessed coordinate or a held point says nothing of reach.
        const fusion::Source seen = options_.one_camera ? fusion::Source::kFrontOnly : fusion::Source::kBothViews;
        if (!p || p->source != seen) continue;
        // A foot's reach counts only while it stands on the floor (flat, as in the rest pose): a
        // pointed foot reaches further than the rest pose's straight leg.
        if (l.group == kLegs && p->position.y() > kGrounded) continue;
        Eigen::Vector3d d = options_.height_m * (p->position + points.travel) -
                            RolePosition(skeleton_, world, roles_[static_cast<size_t>(l.anchor)]);
        if (options_.one_camera) d.z() = 0;
        const double length = straight(l.anchor, l.tip) * options_.height_m * Scale(proportions_, l.group);
        ratios[l.group].push_back(Scale(proportions_, l.group) * d.norm() / length);
      }
    }
    const double lo = 1 - options_.proportion_range, hi = 1 + options_.proportion_range;
    // Fewer than a few extended-limb samples say nothing: keep the rig's proportion.
    // Arms: the 90th percentile (a hand reaches its full length now and then); legs: the median
    // of the standing frames (a standing leg is straight).
    if (ratios[kArms].size() >= 4) proportions_.arms = std::clamp(Percentile(ratios[kArms], 0.9), lo, hi);
    if (ratios[kLegs].size() >= 4) proportions_.legs = std::clamp(Percentile(ratios[kLegs], 0.5), lo, hi);
    // The rest of the standing height (hip joints to head top) is the trunk's.
    const double leg = at_rest(R::kLeftHip).y(), top = at_rest(R::kHeadTop).y();
    proportions_.trunk = std::clamp((top - leg * proportions_.legs) / (top - leg), lo, hi);
    BuildSkeleton();
  }
  return Status::Ok();
}

Status Pose3dRunner::Push(int frame, const fusion::TrackedFrame3d& points, std::vector<PoseFrame>* ready) {
  if (!fitted_) {
    buffered_.emplace_back(frame, points);
    if (static_cast<int>(buffered_.size()) < options_.proportion_frames) return Status::Ok();
    return Finish(ready);
  }
  PoseFrame out;
  GEOMOCAP_RETURN_IF_ERROR(SolveFrame(frame, points, &out));
  ready->push_back(std::move(out));
  return Status::Ok();
}

Status Pose3dRunner::Finish(std::vector<PoseFrame>* ready) {
  if (fitted_ || buffered_.empty()) return Status::Ok();
  GEOMOCAP_RETURN_IF_ERROR(FitProportions());
  fitted_ = true;
  warm_ = rig::RestPose(skeleton_);
  for (const auto& [frame, points] : buffered_) {
    PoseFrame out;
    GEOMOCAP_RETURN_IF_ERROR(SolveFrame(frame, points, &out));
    ready->push_back(std::move(out));
  }
  buffered_.clear();
  return Status::Ok();
}

rig::Clip MakeClip(const rig::Skeleton& skeleton, const std::vector<PoseFrame>& poses, double frame_time_s) {
  rig::Clip clip;
  clip.skeleton = skeleton;
  clip.frame_time_s = frame_time_s;
  const size_t n = skeleton.joints.size();
  const bool confidence = !poses.empty() && std::all_of(poses.begin(), poses.end(), [&](const PoseFrame& p) { return p.confidence.size() == n; });
  for (const PoseFrame& p : poses) {
    while (!clip.poses.empty() && clip.num_frames() < p.frame - poses.front().frame) {
      clip.poses.push_back(clip.poses.back());
      if (confidence) clip.confidence.insert(clip.confidence.end(), n, 0.0f);
    }
    clip.poses.push_back(p.pose);
    if (confidence) clip.confidence.insert(clip.confidence.end(), p.confidence.begin(), p.confidence.end());
  }
  return clip;
}

void AppendJoints3dRows(const rig::Skeleton& skeleton, const PoseFrame& pose, std::string* csv) {
  std::vector<Eigen::Isometry3d> world(skeleton.joints.size());
  if (!rig::ComputeWorldTransforms(skeleton, pose.pose, world)) return;
  char line[200];
  for (size_t j = 0; j < world.size(); ++j) {
    const Eigen::Vector3d p = world[j].translation();
    std::snprintf(line, sizeof line, "%d,%s,%.4f,%.4f,%.4f\n", pose.frame, skeleton.joints[j].name.c_str(), p.x(), p.y(), p.z());
    csv->append(line);
  }
}

namespace {

// The roles the evaluation compares, by row.
struct EvalGroup {
  const char* what;
  std::vector<R> roles;
};
const std::vector<EvalGroup>& EvalGroups() {
  static const std::vector<EvalGroup> groups = {
      {"extremity ends (targets)", {R::kHeadTop, R::kLeftHandTip, R::kRightHandTip, R::kLeftToe, R::kRightToe}},
      {"wrists and ankles", {R::kLeftWrist, R::kRightWrist, R::kLeftAnkle, R::kRightAnkle}},
      {"elbows and knees", {R::kLeftElbow, R::kRightElbow, R::kLeftKnee, R::kRightKnee}},
      {"shoulders and hips", {R::kLeftShoulder, R::kRightShoulder, R::kLeftHip, R::kRightHip}},
  };
  return groups;
}

// The flexion at `middle`: 0 for a straight limb, degrees.
double Flexion(const Eigen::Vector3d& a, const Eigen::Vector3d& middle, const Eigen::Vector3d& b) {
  const Eigen::Vector3d u = middle - a, v = b - middle;
  const double c = u.dot(v) / std::max(1e-12, u.norm() * v.norm());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180 / std::numbers::pi;
}

Pose3dEvalRow Summarise(const char* what, const char* unit, std::vector<double> v) {
  Pose3dEvalRow row{what, unit, static_cast<long>(v.size()), 0, 0};
  if (!v.empty()) row.median = Percentile(v, 0.5), row.p90 = Percentile(v, 0.9);
  return row;
}

}  // namespace

StatusOr<Pose3dEvalResult> EvaluatePose3d(const std::filesystem::path& front_view, const std::filesystem::path& side_view,
                                          const rig::RigDefinition& rig, const rig::BoneMap& map, const Pose3dEvalOptions& options) {
  const bool one_camera = side_view.empty();
  Pose3dOptions po = options.pose;
  po.one_camera = one_camera;
  GEOMOCAP_ASSIGN_OR_RETURN(Pose3dRunner runner, Pose3dRunner::Create(rig, map, po));
  const double h = po.height_m;
  GEOMOCAP_ASSIGN_OR_RETURN(const eval::GroundTruth truth, eval::ReadTruthJson(front_view));
  // Truth indices: the compared roles, the extremities, the hips.
  std::vector<R> wanted = {R::kHips};
  for (const EvalGroup& g : EvalGroups()) wanted.insert(wanted.end(), g.roles.begin(), g.roles.end());
  GEOMOCAP_ASSIGN_OR_RETURN(const std::vector<int> truth_index, TruthRoleIndices(truth, wanted, front_view));
  auto truth_at = [&](size_t frame, R role) {
    const size_t i = static_cast<size_t>(std::find(wanted.begin(), wanted.end(), role) - wanted.begin());
    const std::array<double, 3>& p = truth.frames[frame].roles_3d[static_cast<size_t>(truth_index[i])];
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };

  GEOMOCAP_ASSIGN_OR_RETURN(auto front_files, media::ListImageFiles((front_view / "masks").string()));
  media::MaskSequence front(std::move(front_files));
  std::optional<media::MaskSequence> side;
  if (!one_camera) {
    GEOMOCAP_ASSIGN_OR_RETURN(auto side_files, media::ListImageFiles((side_view / "masks").string()));
    side.emplace(std::move(side_files));
    if (front.size() != side->size()) {
      return DataError("the views differ in length: " + std::to_string(front.size()) + " and " + std::to_string(side->size()) + " masks");
    }
  }
  std::optional<Track3dRunner> tracker;
  if (options.input == Pose3dInput::kTracked) {
    tracker.emplace(options.track);
    GEOMOCAP_RETURN_IF_ERROR(tracker->Validate());
  }
  const size_t n = std::min(front.size(), truth.frames.size());
  for (size_t i = 0; i < n; ++i) {
    if (truth.frames[i].roles_3d.size() != truth.role_names.size()) {
      return DataError("'" + (front_view / "truth.json").string() + "': frames[" + std::to_string(i) + "] has no roles_3d");
    }
  }

  Pose3dEvalResult result;
  std::vector<double> distances[4], elbow, knee, solve_ms;
  const rig::Skeleton* skeleton = nullptr;
  std::vector<Eigen::Isometry3d> world;
  auto score = [&](const PoseFrame& p) {
    skeleton = &runner.skeleton();
    world.resize(skeleton->joints.size());
    rig::ComputeWorldTransforms(*skeleton, p.pose, world);
    const size_t f = static_cast<size_t>(p.frame);
    auto ours = [&](R role) { return RolePosition(*skeleton, world, runner.roles()[static_cast<size_t>(role)]); };
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    int count = 0;
    for (const EvalGroup& g : EvalGroups()) {
      for (R r : g.roles) offset += ours(r) - truth_at(f, r), ++count;
    }
    offset /= count;
    for (size_t g = 0; g < EvalGroups().size(); ++g) {
      for (R r : EvalGroups()[g].roles) distances[g].push_back(100 * (ours(r) - offset - truth_at(f, r)).norm());
    }
    const R arm[2][3] = {{R::kLeftShoulder, R::kLeftElbow, R::kLeftWrist}, {R::kRightShoulder, R::kRightElbow, R::kRightWrist}};
    const R leg[2][3] = {{R::kLeftHip, R::kLeftKnee, R::kLeftAnkle}, {R::kRightHip, R::kRightKnee, R::kRightAnkle}};
    for (int side_index = 0; side_index < 2; ++side_index) {
      const R* a = arm[side_index];
      const R* l = leg[side_index];
      elbow.push_back(std::abs(Flexion(ours(a[0]), ours(a[1]), ours(a[2])) - Flexion(truth_at(f, a[0]), truth_at(f, a[1]), truth_at(f, a[2]))));
      knee.push_back(std::abs(Flexion(ours(l[0]), ours(l[1]), ours(l[2])) - Flexion(truth_at(f, l[0]), truth_at(f, l[1]), truth_at(f, l[2]))));
    }
    bool outside = false;
    for (size_t j = 1; j < skeleton->joints.size() && !outside; ++j) {
      outside = !ik::WithinLimits(p.pose.local_rotations[j], skeleton->joints[j].rotation_order, runner.limits()[j]);
    }
    result.frames_outside_limits += outside ? 1 : 0;
    solve_ms.push_back(p.solve_ms);
    ++result.frames;
  };

  // The truth's centre target: the true hips raised as the rig's centre point sits above its root.
  const double centre_above_root = (po.centre_height - rig.skeleton.joints[0].rest_offset.y()) * h;
  cv::Mat fm, sm;
  fusion::TrackedFrame3d points;
  std::vector<PoseFrame> ready;
  for (size_t i = 0; i < n; ++i) {
    if (tracker) {
      GEOMOCAP_RETURN_IF_ERROR(front.Read(i, &fm));
      if (side) GEOMOCAP_RETURN_IF_ERROR(side->Read(i, &sm));
      GEOMOCAP_RETURN_IF_ERROR(tracker->Run(fm, side ? sm : cv::Mat(), static_cast<int>(i), &points));
    } else {
      points = fusion::TrackedFrame3d{};
      for (int k = 0; k < fusion::kNumLabels; ++k) {
        fusion::Point3d p;
        p.label = k;
        p.position = truth_at(i, kExtremityRoles[static_cast<size_t>(k)]) / h;
        p.source = one_camera ? fusion::Source::kFrontOnly : fusion::Source::kBothViews;
        points.points[static_cast<size_t>(k)] = p;
      }
      points.centre = (truth_at(i, R::kHips) + Eigen::Vector3d(0, centre_above_root, 0)) / h;
    }
    ready.clear();
    GEOMOCAP_RETURN_IF_ERROR(runner.Push(static_cast<int>(i), points, &ready));
    for (const PoseFrame& p : ready) score(p);
  }
  ready.clear();
  GEOMOCAP_RETURN_IF_ERROR(runner.Finish(&ready));
  for (const PoseFrame& p : ready) score(p);

  for (size_t g = 0; g < EvalGroups().size(); ++g) result.rows.push_back(Summarise(EvalGroups()[g].what, "cm", distances[g]));
  result.rows.push_back(Summarise("elbow flexion", "deg", elbow));
  result.rows.push_back(Summarise("knee flexion", "deg", knee));
  result.solve_ms_median = Percentile(solve_ms, 0.5);
  result.proportions = runner.proportions();
  return result;
}

}  // namespace geomocap::pipeline
