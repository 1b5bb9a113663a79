#include "geomocap/ik/planar_body.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "geomocap/rig/kinematics.h"

namespace geomocap::ik {
namespace {

using nlohmann::json;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// Image pixels (y down) <-> the plane of the IK (y up).
Eigen::Vector2d ToPlane(const Eigen::Vector2d& p) { return {p.x(), -p.y()}; }
Eigen::Vector2d ToImage(const Eigen::Vector2d& p) { return {p.x(), -p.y()}; }

StatusOr<std::pair<double, double>> ReadRange(const json& limb, const char* key, const std::string& where) {
  const auto it = limb.find(key);
  const std::string w = where + "." + key;
  if (it == limb.end()) return DataError(w + ": missing");
  if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number()) {
    return DataError(w + ": expected [min, max] in degrees");
  }
  const double lo = (*it)[0].get<double>(), hi = (*it)[1].get<double>();
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi || lo < -180 || hi > 180) {
    return DataError(w + ": expected min <= max within [-180, 180] degrees");
  }
  return std::make_pair(lo * kDeg, hi * kDeg);
}

}  // namespace

const char* LimbName(Limb limb) {
  switch (limb) {
    case Limb::kLeftArm: return "left_arm";
    case Limb::kRightArm: return "right_arm";
    case Limb::kLeftLeg: return "left_leg";
    case Limb::kRightLeg: return "right_leg";
  }
  return "?";
}

StatusOr<PlanarLimits> ParsePlanarLimits(std::string_view text, const std::string& name) {
  const json doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return DataError(name + ": not valid JSON");
  if (!doc.is_object()) return DataError(name + ": the top level must be an object");
  const auto version = doc.find("version");
  if (version == doc.end() || !version->is_number_integer() || version->get<int>() != 1) {
    return DataError(name + ": \"version\" must be the integer 1 (the only version this build reads)");
  }
  PlanarLimits out;
  if (const auto it = doc.find("name"); it != doc.end() && it->is_string()) out.name = it->get<std::string>();
  const auto cog = doc.find("cog_height");
  if (cog == doc.end() || !cog->is_number() || !(cog->get<double>() > 0 && cog->get<double>() < 1)) {
    return DataError(name + ".cog_height: expected a number in (0, 1), a fraction of the standing height");
  }
  out.cog_height = cog->get<double>();
  const auto limbs = doc.find("limbs");
  if (limbs == doc.end() || !limbs->is_object()) return DataError(name + ".limbs: missing or not an object");
  for (int k = 0; k < kNumLimbs; ++k) {
    const std::string where = name + ".limbs." + LimbName(static_cast<Limb>(k));
    const auto limb = limbs->find(LimbName(static_cast<Limb>(k)));
    if (limb == limbs->end() || !limb->is_object()) return DataError(where + ": missing or not an object");
    PlanarLimbLimits& l = out.limbs[static_cast<size_t>(k)];
    GEOMOCAP_ASSIGN_OR_RETURN(const auto link1, ReadRange(*limb, "link1_deg", where));
    GEOMOCAP_ASSIGN_OR_RETURN(const auto bend, ReadRange(*limb, "bend_deg", where));
    l.link1_min = link1.first, l.link1_max = link1.second;
    l.bend_min = bend.first, l.bend_max = bend.second;
    const auto prefer = limb->find("prefer_middle");
    if (prefer == limb->end() || !prefer->is_string() || (*prefer != "down" && *prefer != "outward")) {
      return DataError(where + ".prefer_middle: expected \"down\" or \"outward\"");
    }
    l.prefer_down = *prefer == "down";
  }
  return out;
}

StatusOr<PlanarLimits> LoadPlanarLimits(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError("'" + path.string() + "': cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  return ParsePlanarLimits(text.str(), "'" + path.string() + "'");
}

StatusOr<PlanarBody> PlanarBodyFromRig(const rig::RigDefinition& rig, const rig::BoneMap& map, const PlanarLimits& limits) {
  GEOMOCAP_ASSIGN_OR_RETURN(const rig::ResolvedBoneMap roles, rig::ResolveBoneMap(map, rig.skeleton));
  std::vector<Eigen::Isometry3d> world(static_cast<size_t>(rig.skeleton.num_joints()));
  if (!rig::ComputeWorldTransforms(rig.skeleton, rig::RestPose(rig.skeleton), world)) {
    return InternalError("rig '" + rig.name + "': forward kinematics of the rest pose failed");
  }
  auto at = [&](rig::BoneRole role) -> Eigen::Vector3d {
    const rig::ResolvedBonePoint& p = roles[static_cast<size_t>(role)];
    const Eigen::Isometry3d& t = world[static_cast<size_t>(p.joint)];
    const auto& joint = rig.skeleton.joints[static_cast<size_t>(p.joint)];
    return p.end_site && joint.end_site ? Eigen::Vector3d(t * *joint.end_site) : t.translation();
  };
  using R = rig::BoneRole;
  const double sole = std::min(at(R::kLeftToe).y(), at(R::kRightToe).y());
  const double height = at(R::kHeadTop).y() - sole;
  if (!(height > 0)) return DataError("rig '" + rig.name + "': the head top is not above the toes in the rest pose");
  PlanarBody body;
  body.cog_height = limits.cog_height;
  body.hip_height = (at(R::kHips).y() - sole) / height;
  body.shoulder_height = ((at(R::kLeftShoulder).y() + at(R::kRightShoulder).y()) / 2 - sole) / height;
  body.shoulder_half_width = std::abs(at(R::kLeftShoulder).x() - at(R::kRightShoulder).x()) / 2 / height;
  body.hip_half_width = std::abs(at(R::kLeftHip).x() - at(R::kRightHip).x()) / 2 / height;
  // Arms: shoulder -> elbow -> hand tip. Legs: hip -> knee, then the knee's height above the
  // sole (the foot point is the lowest part of the foot; the toe's reach forward is depth, not
  // seen from the front).
  const R arm[2][3] = {{R::kLeftShoulder, R::kLeftElbow, R::kLeftHandTip}, {R::kRightShoulder, R::kRightElbow, R::kRightHandTip}};
  const R leg[2][2] = {{R::kLeftHip, R::kLeftKnee}, {R::kRightHip, R::kRightKnee}};
  for (int side = 0; side < 2; ++side) {
    TwoLinkChain& a = body.limbs[static_cast<size_t>(side)];
    a.l1 = (at(arm[side][1]) - at(arm[side][0])).norm() / height;
    a.l2 = (at(arm[side][2]) - at(arm[side][1])).norm() / height;
    TwoLinkChain& l = body.limbs[static_cast<size_t>(2 + side)];
    l.l1 = (at(leg[side][1]) - at(leg[side][0])).norm() / height;
    l.l2 = (at(leg[side][1]).y() - sole) / height;
  }
  for (int k = 0; k < kNumLimbs; ++k) {
    TwoLinkChain& c = body.limbs[static_cast<size_t>(k)];
    const PlanarLimbLimits& l = limits.limbs[static_cast<size_t>(k)];
    if (!(c.l1 > 0 && c.l2 > 0)) return DataError("rig '" + rig.name + "': the " + LimbName(static_cast<Limb>(k)) + " has a zero-length link");
    c.link1_min = l.link1_min, c.link1_max = l.link1_max;
    c.bend_min = l.bend_min, c.bend_max = l.bend_max;
    body.prefer_down[static_cast<size_t>(k)] = l.prefer_down;
  }
  return body;
}

PlanarBodyFitter::PlanarBodyFitter(const PlanarBody& body, int height_frames) : body_(body), height_frames_(std::max(1, height_frames)) {
  heights_.reserve(static_cast<size_t>(height_frames_));
  sorted_.reserve(static_cast<size_t>(height_frames_));
}

Status PlanarBodyFitter::Fit(const PlanarFrame& frame, int index, PlanarBodyPose* out) {
  const SilhouetteMeasures& m = frame.measures;
  auto where = [index] { return "frame " + std::to_string(index); };  // built on error only
  if (!std::isfinite(m.centre_of_gravity.x) || !std::isfinite(m.centre_of_gravity.y) || !std::isfinite(m.height) ||
      !std::isfinite(m.torso_angle)) {
    return InvalidArgumentError(where() + ": the silhouette measures are not finite");
  }
  // The scale: the median height of the first frames, then fixed for the clip.
  if (static_cast<int>(heights_.size()) < height_frames_ && m.height > 0) {
    heights_.push_back(m.height);
    sorted_.assign(heights_.begin(), heights_.end());  // reserved: no allocation
    std::nth_element(sorted_.begin(), sorted_.begin() + static_cast<long>(sorted_.size() / 2), sorted_.end());
    height_px_ = sorted_[sorted_.size() / 2];
  }
  if (!(height_px_ > 0)) return InvalidArgumentError(where() + ": no silhouette height yet to scale the body by");
  const double h = height_px_;

  // The torso axis, pointing up, in the plane (y up). An invalid torso angle: upright.
  Eigen::Vector2d up(0, 1);
  if (m.torso_valid) {
    up = Eigen::Vector2d(std::cos(m.torso_angle), -std::sin(m.torso_angle));  // image y down -> plane y up
    if (up.y() < 0) up = -up;
  }
  const Eigen::Vector2d side(up.y(), -up.x());  // the subject's left: the image's right when upright
  const Eigen::Vector2d cog = ToPlane({m.centre_of_gravity.x, m.centre_of_gravity.y});
  const Eigen::Vector2d hips = cog + up * (body_.hip_height - body_.cog_height) * h;
  const Eigen::Vector2d neck = cog + up * (body_.shoulder_height - body_.cog_height) * h;
  out->hips = ToImage(hips);
  out->neck = ToImage(neck);
  out->head_top = ToImage(cog + up * (1 - body_.cog_height) * h);
  out->torso_angle = std::atan2(up.x(), up.y());
  const double down_angle = std::atan2(-up.y(), -up.x());

  const Eigen::Vector2d anchors[kNumLimbs] = {neck + side * body_.shoulder_half_width * h, neck - side * body_.shoulder_half_width * h,
                                               hips + side * body_.hip_half_width * h, hips - side * body_.hip_half_width * h};
  const Eigen::Vector2d outward[kNumLimbs] = {side, -side, side, -side};
  for (int k = 0; k < kNumLimbs; ++k) {
    const size_t kk = static_cast<size_t>(k);
    TwoLinkChain chain = body_.limbs[kk];
    chain.l1 *= h;
    chain.l2 *= h;
    PlanarLimbState& s = out->limbs[kk];
    s.anchor = ToImage(anchors[k]);
    const std::optional<Eigen::Vector2d>& point = frame.points[kk + 1];  // points[0] is the head
    if (point && point->allFinite()) {
      const TwoLinkResult r = SolveTwoLink(chain, anchors[k], down_angle, ToPlane(*point), previous_[kk],
                                           body_.prefer_down[kk] ? Eigen::Vector2d(-up) : outward[k]);
      s.pose = r.pose;
      s.middle = ToImage(r.middle);
      s.tip = ToImage(r.tip);
      s.held = false;
      s.exact = r.exact;
      s.error_px = r.error;
      previous_[kk] = r.pose;
      continue;
    }
    // No point: the previous pose, or hanging along the torso, within the limits.
    TwoLinkPose pose = previous_[kk].value_or(TwoLinkPose{std::clamp(0.0, chain.link1_min, chain.link1_max),
                                                           std::clamp(0.0, chain.bend_min, chain.bend_max)});
    Eigen::Vector2d middle, tip;
    TwoLinkForward(chain, anchors[k], down_angle, pose, &middle, &tip);
    s.pose = pose;
    s.middle = ToImage(middle);
    s.tip = ToImage(tip);
    s.held = true;
    s.exact = false;
    s.error_px = 0;
  }
  return Status::Ok();
}

}  // namespace geomocap::ik
