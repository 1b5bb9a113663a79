#include "geomocap/pipeline/pose3d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>

#include <opencv2/imgproc.hpp>

#include "geomocap/eval/ground_truth.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/pipeline/truth_roles.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/core/percentile.h"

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
  if (!body_fit.IsValid(error)) return false;
  if (!(radius_scale > 0.2 && radius_scale < 5)) return fail("radius_scale must be in (0.2, 5)");
  if (!(points_weight >= 0 && std::isfinite(points_weight))) return fail("points_weight must be finite and >= 0");
  if (field_cells < 16 || field_cells > 1000) return fail("field_cells must be in [16, 1000]");
  if (cover_samples < 0 || cover_samples > 10000) return fail("cover_samples must be in [0, 10000]");
  if (!(frame_rate_hz > 0 && frame_rate_hz < 10000)) return fail("frame_rate_hz must be positive");
  if (!(walk_speed > 0) || !(heading_window_s > 0) || !(heading_weight >= 0)) return fail("walk_speed and heading_window_s must be positive, heading_weight >= 0");
  if (!(heading_steady_s >= heading_window_s && heading_steady_s < 60) || !(heading_steady_share >= 0 && heading_steady_share <= 1)) {
    return fail("heading_steady_s must be in [heading_window_s, 60), heading_steady_share in [0, 1]");
  }
  if (!(assumed_fov_deg > 5 && assumed_fov_deg < 170)) return fail("assumed_fov_deg must be in (5, 170)");
  if (!(contact_band >= 0 && contact_band < 0.5) || !(contact_label_speed >= 0)) return fail("contact_band must be in [0, 0.5), contact_label_speed >= 0");
  if (!(contact_height > 0 && contact_height < 0.5) || !(contact_speed > 0) || !(contact_release > 0 && contact_release < 0.5) ||
      contact_window_frames < 2 || contact_window_frames > 100) {
    return fail("contact_height and contact_release must be in (0, 0.5), contact_speed positive, contact_window_frames in [2, 100]");
  }
  if (!(floor_weight >= 0 && std::isfinite(floor_weight)) || !(lock_weight >= 0 && std::isfinite(lock_weight))) {
    return fail("floor_weight and lock_weight must be finite and >= 0");
  }
  return true;
}

const char* PoseFitName(Pose3dOptions::Fit fit) { return fit == Pose3dOptions::Fit::kPoints ? "points" : "images"; }

bool ParsePoseFit(const std::string& name, Pose3dOptions::Fit* fit) {
  for (const auto f : {Pose3dOptions::Fit::kImages, Pose3dOptions::Fit::kPoints}) {
    if (name == PoseFitName(f)) return *fit = f, true;
  }
  return false;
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
  ik::TravelHeadingOptions ho;
  ho.frame_rate_hz = options.frame_rate_hz;
  ho.walk_speed = options.walk_speed;
  ho.window_s = options.heading_window_s;
  ho.steady_window_s = options.heading_steady_s;
  ho.steady_share = options.heading_steady_share;
  ho.weight = options.heading_weight;
  r.heading_.emplace(ho);
  ik::FootContactOptions co;
  co.frame_rate_hz = options.frame_rate_hz;
  co.height = options.contact_height * options.height_m;
  co.speed = options.contact_speed * options.height_m;
  co.window_frames = options.contact_window_frames;
  co.release = options.contact_release * options.height_m;
  for (auto& c : r.contacts_) c.emplace(co);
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
  // The capsule body and its fitter on the same skeleton; the soles below the ankles and toes
  // (the rest pose stands on y = 0).
  auto body = ik::MakeBodyModel(skeleton_, roles_, h, options_.radius_scale);
  body_ = body.ok() ? std::move(*body) : ik::BodyModel{};
  ik::BodyFitter::Options fo = options_.body_fit;
  if (fo.stiffness.empty()) fo.stiffness = rig_.stiffness;
  if (!fo.cancelled) fo.cancelled = options_.solver.cancelled;  // one flag stops either fit inside a frame
  fitter_.emplace(skeleton_, rig_.limits, body_, fo);
  const std::vector<Eigen::Isometry3d> scaled_rest = RestWorld(skeleton_);
  const R ankles[2] = {R::kLeftAnkle, R::kRightAnkle}, toes[2] = {R::kLeftToe, R::kRightToe};
  for (int side = 0; side < 2; ++side) {
    const double ankle_y = RolePosition(skeleton_, scaled_rest, roles_[static_cast<size_t>(ankles[side])]).y();
    const double toe_y = RolePosition(skeleton_, scaled_rest, roles_[static_cast<size_t>(toes[side])]).y();
    const rig::ResolvedBonePoint& toe = roles_[static_cast<size_t>(toes[side])];
    sole_local_heel_[static_cast<size_t>(side)] = Eigen::Vector3d(0, -ankle_y, 0);
    sole_local_toe_[static_cast<size_t>(side)] =
        Eigen::Vector3d(0, -toe_y, 0) + (toe.end_site ? *skeleton_.joints[static_cast<size_t>(toe.joint)].end_site : Eigen::Vector3d::Zero());
  }
}

ik::AffineCamera Pose3dRunner::Camera(const fusion::ViewCamera& c) const {
  ik::AffineCamera a;
  const double s = c.px_per_height / options_.height_m;  // pixels per metre
  if (c.side) {
    a.a << 0, 0, -s, 0, -s, 0;
  } else {
    a.a << s, 0, 0, 0, -s, 0;
  }
  a.b = Eigen::Vector2d(c.origin_x, c.origin_y);
  return a;
}

void Pose3dRunner::BuildField(const PoseViewImage& image, Fields* fields, int v) const {
  fields->valid[static_cast<size_t>(v)] = false;
  if (image.mask == nullptr || image.mask->empty() || image.box.height < 4 || image.box.width < 1) return;
  const cv::Mat& mask = *image.mask;
  ik::SilhouetteField& f = fields->view[static_cast<size_t>(v)];
  const double cell = std::max(0.5, image.box.height / static_cast<double>(options_.field_cells));
  const double margin = 0.3 * image.box.height;
  const int cols = std::max(2, static_cast<int>(std::ceil((image.box.width + 2 * margin) / cell)));
  const int rows = std::max(2, static_cast<int>(std::ceil((image.box.height + 2 * margin) / cell)));
  f.cols = cols, f.rows = rows, f.cell_px = cell;
  f.origin = Eigen::Vector2d(image.box.x - margin + 0.5 * cell, image.box.y - margin + 0.5 * cell);
  f.height_px = image.box.height;
  field_mask_.create(rows, cols, CV_8UC1);
  long inside = 0;
  for (int r = 0; r < rows; ++r) {
    uint8_t* out = field_mask_.ptr<uint8_t>(r);
    const int y = static_cast<int>(std::lround(f.origin.y() + r * cell));
    const uint8_t* row = y >= 0 && y < mask.rows ? mask.ptr<uint8_t>(y) : nullptr;
    for (int c = 0; c < cols; ++c) {
      const int x = static_cast<int>(std::lround(f.origin.x() + c * cell));
      out[c] = row != nullptr && x >= 0 && x < mask.cols && row[x] ? 255 : 0;
      inside += out[c] ? 1 : 0;
    }
  }
  if (inside == 0) return;
  cv::distanceTransform(field_mask_, field_in_, cv::DIST_L2, cv::DIST_MASK_3);
  cv::bitwise_not(field_mask_, field_mask_);
  cv::distanceTransform(field_mask_, field_out_, cv::DIST_L2, cv::DIST_MASK_3);
  f.signed_distance.resize(static_cast<size_t>(rows) * static_cast<size_t>(cols));
  for (int r = 0; r < rows; ++r) {
    const float* din = field_in_.ptr<float>(r);
    const float* dout = field_out_.ptr<float>(r);
    float* sd = f.signed_distance.data() + static_cast<size_t>(r) * static_cast<size_t>(cols);
    // The boundary lies half a cell from the first cell past it.
    for (int c = 0; c < cols; ++c) sd[c] = static_cast<float>(cell) * (din[c] > 0 ? din[c] - 0.5f : -(dout[c] - 0.5f));
  }
  // Samples to cover: per block of k x k cells, its most interior cell inside the person, so
  // that a thin limb crossing a block gives a sample on its axis.
  f.samples.clear();
  if (options_.cover_samples > 0) {
    const int k = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(inside) / options_.cover_samples))));
    for (int r0 = 0; r0 < rows; r0 += k) {
      for (int c0 = 0; c0 < cols; c0 += k) {
        float best = 0;
        int br = -1, bc = -1;
        for (int r = r0; r < std::min(rows, r0 + k); ++r) {
          const float* sd = f.signed_distance.data() + static_cast<size_t>(r) * static_cast<size_t>(cols);
          for (int c = c0; c < std::min(cols, c0 + k); ++c) {
            if (sd[c] > best) best = sd[c], br = r, bc = c;
          }
        }
        if (br >= 0) f.samples.push_back(f.origin + cell * Eigen::Vector2d(bc, br));
      }
    }
  }
  fields->bottom_px[static_cast<size_t>(v)] = static_cast<float>(image.box.y + image.box.height - 1);
  fields->image_rows[static_cast<size_t>(v)] = mask.rows;
  fields->valid[static_cast<size_t>(v)] = true;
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

Status Pose3dRunner::SolveFrame(int frame, const fusion::TrackedFrame3d& points, const Fields* fields, PoseFrame* out) {
  out->frame = frame;
  out->targets = static_cast<int>(std::count_if(points.points.begin(), points.points.end(), [](const auto& p) { return p.has_value(); }));
  const auto start = std::chrono::steady_clock::now();
  if (options_.fit == Pose3dOptions::Fit::kImages) {
    GEOMOCAP_RETURN_IF_ERROR(SolveImages(points, fields, out).WithContext("frame " + std::to_string(frame) + ": "));
  } else {
    const std::vector<ik::Target> targets = Targets(points);
    ik::Solver::Summary summary;
    GEOMOCAP_RETURN_IF_ERROR(solver_->Solve(targets, &warm_, &summary).WithContext("frame " + std::to_string(frame) + ": "));
    out->residual_m = summary.residual;
  }
  out->solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  out->pose = warm_;
  out->confidence = Confidence(points);
  if (fields != nullptr) Measure(points, *fields, out);
  return Status::Ok();
}

Status Pose3dRunner::SolveImages(const fusion::TrackedFrame3d& points, const Fields* fields, PoseFrame* out) {
  ik::FitProblem problem;
  const bool images = fields != nullptr && (fields->valid[0] || fields->valid[1]);
  if (!images) {
    // No silhouettes: the fused points as 3D targets, as the points fit takes them.
    problem.targets = Targets(points);
  } else {
    for (int v = 0; v < 2; ++v) {
      const auto& camera = points.cameras[static_cast<size_t>(v)];
      if (!camera || !fields->valid[static_cast<size_t>(v)]) continue;
      ik::ViewEvidence view;
      view.camera = Camera(*camera);
      view.silhouette = &fields->view[static_cast<size_t>(v)];
      for (int k = 0; k < fusion::kNumLabels; ++k) {
        const auto& p = points.points[static_cast<size_t>(k)];
        if (!p || p->source == fusion::Source::kHeld || !p->image[static_cast<size_t>(v)]) continue;
        const rig::ResolvedBonePoint& role = roles_[static_cast<size_t>(kExtremityRoles[static_cast<size_t>(k)])];
        const ImagePoint& px = *p->image[static_cast<size_t>(v)];
        view.targets.push_back({role.joint, role.end_site, Eigen::Vector3d::Zero(), Eigen::Vector2d(px.x, px.y), 1.0});
      }
      problem.views.push_back(std::move(view));
    }
    if (options_.points_weight > 0) {
      // The fused points too, weakly: where two views agree they hold the depth, and the
      // centre of gravity places the trunk, the basin the image terms then refine in.
      for (ik::Target t : Targets(points)) {
        t.weight *= options_.points_weight;
        problem.targets.push_back(t);
      }
    }
  }
  // Heading from the travel: the silhouettes' displacement over the window. One camera sees no
  // depth; a person walking toward it grows: z = D0 (1 - s0 / s) for a pinhole at distance D0
  // (heights) = focal / s0.
  Eigen::Vector3d travel = points.travel;
  if (images && !points.cameras[1] && points.cameras[0] && fields->valid[0]) {
    const double s = points.cameras[0]->px_per_height;
    if (first_px_per_height_ <= 0) first_px_per_height_ = s;
    const double focal = 0.5 * fields->image_rows[0] / std::tan(0.5 * options_.assumed_fov_deg * std::numbers::pi / 180);
    if (s > 0) travel.z() = focal / first_px_per_height_ * (1 - first_px_per_height_ / s);
  }
  Eigen::Vector3d facing;
  const double facing_weight = heading_->Push(travel, &facing);
  if (facing_weight > 0) {
    problem.facing = facing;
    problem.facing_weight = facing_weight;
    out->heading_from_travel = true;
  }
  if (images) ContactTargets(points, fields, &problem, out);  // without silhouettes, the points fit's targets alone
  ik::BodyFitter::Summary summary;
  GEOMOCAP_RETURN_IF_ERROR(fitter_->Solve(problem, &warm_, &summary));
  out->residual_m = images ? summary.label_rms : summary.target_rms;
  if (images) PushSoles();
  return Status::Ok();
}

// Foot contacts. A foot standing by its fitted motion (ik/foot_contact.h) has its ball held on
// the floor where it stands; one whose label stands still at the silhouette's bottom (within
// contact_band of the height, moving less than contact_label_speed heights a frame) has its
// ball pulled to the floor; either way the heel too while it was low in the last fit.
void Pose3dRunner::ContactTargets(const fusion::TrackedFrame3d& points, const Fields* fields, ik::FitProblem* problem, PoseFrame* out) {
  const R toes[2] = {R::kLeftToe, R::kRightToe}, ankles[2] = {R::kLeftAnkle, R::kRightAnkle};
  for (int side = 0; side < 2; ++side) {
    const size_t sd = static_cast<size_t>(side);
    std::array<std::optional<Eigen::Vector2d>, 2>& last = label_feet_[sd];
    const auto& p = points.points[static_cast<size_t>(3 + side)];
    bool still = false;
    for (int v = 0; v < 2; ++v) {
      const size_t vv = static_cast<size_t>(v);
      std::optional<Eigen::Vector2d> px;
      if (p && p->source != fusion::Source::kHeld && p->image[vv]) px = Eigen::Vector2d(p->image[vv]->x, p->image[vv]->y);
      const auto& camera = points.cameras[vv];
      if (px && last[vv] && camera && fields->valid[vv]) {
        const double hp = camera->px_per_height;
        const bool low = static_cast<double>(fields->bottom_px[vv]) - px->y() <= options_.contact_band * hp;
        still = still || (low && (*px - *last[vv]).norm() <= options_.contact_label_speed * hp);
      }
      last[vv] = px;
    }
    const std::optional<Eigen::Vector3d>& lock = contacts_[sd]->lock();
    out->foot_contact[sd] = lock.has_value() || still;
    if (!out->foot_contact[sd]) continue;
    const int toe = roles_[static_cast<size_t>(toes[side])].joint;
    const double held = lock && options_.foot_lock ? options_.lock_weight : 0.0;
    // Depth too, with one camera: held across the image only, the feet drifted in depth (the
    // toes' slide over the true contacts 2-2.5x) and the kick's heading went 16 -> 49 degrees.
    const Eigen::Vector3d axes(held, options_.floor_weight, held);
    const Eigen::Vector3d at = lock ? *lock : Eigen::Vector3d::Zero();
    if (axes.maxCoeff() > 0) problem->targets.push_back({toe, false, at, 1.0, sole_local_toe_[sd], axes});
    if ((heel_low_[sd] || still) && options_.floor_weight > 0) {
      const int ankle = roles_[static_cast<size_t>(ankles[side])].joint;
      problem->targets.push_back({ankle, false, Eigen::Vector3d::Zero(), options_.floor_weight, sole_local_heel_[sd], Eigen::Vector3d(0, 1, 0)});
    }
  }
}

// The fitted soles, for the next frame's contacts.
void Pose3dRunner::PushSoles() {
  const R toes[2] = {R::kLeftToe, R::kRightToe}, ankles[2] = {R::kLeftAnkle, R::kRightAnkle};
  const ik::JointFrames& frames = fitter_->frames();
  for (int side = 0; side < 2; ++side) {
    const size_t sd = static_cast<size_t>(side);
    const size_t toe = static_cast<size_t>(roles_[static_cast<size_t>(toes[side])].joint);
    const size_t ankle = static_cast<size_t>(roles_[static_cast<size_t>(ankles[side])].joint);
    contacts_[sd]->Push(frames.position[toe] + frames.rotation[toe] * sole_local_toe_[sd]);
    const Eigen::Vector3d heel = frames.position[ankle] + frames.rotation[ankle] * sole_local_heel_[sd];
    heel_low_[sd] = heel.y() <= options_.contact_height * options_.height_m;
  }
}

void Pose3dRunner::Measure(const fusion::TrackedFrame3d& points, const Fields& fields, PoseFrame* out) {
  ik::JointFrames frames;
  std::vector<Eigen::Isometry3d> world(skeleton_.joints.size());
  if (!rig::ComputeWorldTransforms(skeleton_, out->pose, world)) return;
  frames.position.resize(world.size());
  frames.rotation.resize(world.size());
  for (size_t j = 0; j < world.size(); ++j) frames.position[j] = world[j].translation(), frames.rotation[j] = world[j].rotation();
  double distance = 0;
  int labels = 0;
  for (int v = 0; v < 2; ++v) {
    const auto& camera = points.cameras[static_cast<size_t>(v)];
    if (!camera || !fields.valid[static_cast<size_t>(v)] || body_.capsules.empty()) continue;
    const ik::AffineCamera cam = Camera(*camera);
    ik::ProjectBody(body_, frames, cam, &projected_);
    out->silhouette_iou[static_cast<size_t>(v)] = ik::SilhouetteIoU(projected_, fields.view[static_cast<size_t>(v)], &scratch_);
    for (int k = 0; k < fusion::kNumLabels; ++k) {
      const auto& p = points.points[static_cast<size_t>(k)];
      if (!p || p->source == fusion::Source::kHeld || !p->image[static_cast<size_t>(v)]) continue;
      const Eigen::Vector3d tip = RolePosition(skeleton_, world, roles_[static_cast<size_t>(kExtremityRoles[static_cast<size_t>(k)])]);
      const ImagePoint& px = *p->image[static_cast<size_t>(v)];
      distance += (cam.Project(tip) - Eigen::Vector2d(px.x, px.y)).norm() / camera->px_per_height;
      ++labels;
    }
  }
  if (labels > 0) out->label_distance = distance / labels;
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
    heading_->Reset();
    first_px_per_height_ = 0;
    for (auto& c : contacts_) c->Reset();
    heel_low_ = {};
    label_feet_ = {};
    for (const Buffered& b : buffered_) {
      const int frame = b.frame;
      const fusion::TrackedFrame3d& points = b.points;
      GEOMOCAP_RETURN_IF_ERROR(SolveFrame(frame, points, b.fields ? &*b.fields : nullptr, &scratch));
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

Status Pose3dRunner::Push(int frame, const fusion::TrackedFrame3d& tracked, std::vector<PoseFrame>* ready) {
  fusion::TrackedFrame3d points = tracked;
  if (options_.relabel) options_.relabel(frame, &points);
  if (!fitted_) {
    buffered_.push_back({frame, points, std::nullopt});
    if (static_cast<int>(buffered_.size()) < options_.proportion_frames) return Status::Ok();
    return Finish(ready);
  }
  PoseFrame out;
  GEOMOCAP_RETURN_IF_ERROR(SolveFrame(frame, points, nullptr, &out));
  ready->push_back(std::move(out));
  return Status::Ok();
}

Status Pose3dRunner::Push(int frame, const fusion::TrackedFrame3d& tracked, const PoseImages& images, std::vector<PoseFrame>* ready) {
  fusion::TrackedFrame3d points = tracked;
  if (options_.relabel) options_.relabel(frame, &points);
  Fields fields;
  for (int v = 0; v < 2; ++v) BuildField(images.views[static_cast<size_t>(v)], &fields, v);
  if (!fitted_) {
    buffered_.push_back({frame, points, std::move(fields)});
    if (static_cast<int>(buffered_.size()) < options_.proportion_frames) return Status::Ok();
    return Finish(ready);
  }
  PoseFrame out;
  GEOMOCAP_RETURN_IF_ERROR(SolveFrame(frame, points, &fields, &out));
  ready->push_back(std::move(out));
  return Status::Ok();
}

Status Pose3dRunner::Finish(std::vector<PoseFrame>* ready) {
  if (fitted_ || buffered_.empty()) return Status::Ok();
  GEOMOCAP_RETURN_IF_ERROR(FitProportions());
  fitted_ = true;
  warm_ = rig::RestPose(skeleton_);
  fitter_->Reset();
  heading_->Reset();
  first_px_per_height_ = 0;
  for (auto& c : contacts_) c->Reset();
  heel_low_ = {};
  label_feet_ = {};
  for (const Buffered& b : buffered_) {
    PoseFrame out;
    GEOMOCAP_RETURN_IF_ERROR(SolveFrame(b.frame, b.points, b.fields ? &*b.fields : nullptr, &out));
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
