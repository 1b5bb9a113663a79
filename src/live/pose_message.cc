#include "geomocap/live/pose_message.h"

#include <charconv>
#include <cmath>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

namespace geomocap::live {
namespace {

// Shortest round-trip text of a double (std::to_chars), "null" for a non-finite one.
void Num(double v, std::string* out) {
  if (!std::isfinite(v)) {
    *out += "null";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

void Int(long v, std::string* out) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

// Positions to 0.01 mm and rotations to 1e-7: well inside the page's 1e-4 m, a third of the text.
double Round(double v, double step) { return std::round(v / step) * step; }

void Vec3(const Eigen::Vector3d& v, std::string* out) {
  *out += '[';
  for (int k = 0; k < 3; ++k) {
    if (k > 0) *out += ',';
    Num(Round(v[k], 1e-6), out);
  }
  *out += ']';
}

void Quat(const Eigen::Quaterniond& q, std::string* out) {
  const double c[4] = {q.x(), q.y(), q.z(), q.w()};
  *out += '[';
  for (int k = 0; k < 4; ++k) {
    if (k > 0) *out += ',';
    Num(Round(c[k], 1e-9), out);
  }
  *out += ']';
}

constexpr const char* kLabelNames[label::kNumClasses] = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};

}  // namespace

std::string FormatSkeletonMessage(const rig::Skeleton& skeleton, std::span<const std::string> names, const StreamInfo& info) {
  nlohmann::json bones = nlohmann::json::array();
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const rig::Joint& joint = skeleton.joints[j];
    bones.push_back({{"name", names[j]},
                     {"parent", joint.parent},
                     {"offset", {joint.rest_offset.x(), joint.rest_offset.y(), joint.rest_offset.z()}}});
  }
  nlohmann::json avatar_bones = nlohmann::json::array();
  for (const AvatarBone& b : info.avatar_bones) avatar_bones.push_back({{"role", b.role}, {"node", b.node}, {"bone", b.bone}});
  nlohmann::json labels = nlohmann::json::array();
  for (const char* l : kLabelNames) labels.push_back(l);
  const nlohmann::json m = {{"version", kProtocolVersion}, {"type", "skeleton"},   {"source", info.source},
                            {"fps", info.fps},             {"image", {info.image_size.width, info.image_size.height}},
                            {"units", "m"},                {"up", "+Y"},         {"forward", "+Z"},
                            {"avatar", info.avatar_url},   {"avatar_map", info.avatar_map},
                            {"avatar_bones", avatar_bones},
                            {"avatar_forward", {info.avatar_forward.x(), info.avatar_forward.y(), info.avatar_forward.z()}},
                            {"labels", labels},            {"bones", bones}};
  return m.dump();
}

void FormatPoseMessage(const PoseSample& s, std::span<const std::string> names, std::string* out) {
  (void)names;  // bones go in skeleton order; the names are the skeleton message's
  out->clear();
  *out += "{\"version\":";
  Int(kProtocolVersion, out);
  *out += ",\"type\":\"pose\",\"frame\":";
  Int(s.frame, out);
  *out += ",\"seq\":";
  Int(s.seq, out);
  *out += ",\"time_s\":";
  Num(s.time_s, out);
  *out += ",\"person\":";
  *out += s.person ? "true" : "false";
  *out += ",\"residual_m\":";
  Num(s.residual_m, out);
  *out += ",\"arrival_unix_ms\":";
  Num(std::round(s.arrival_unix_ms * 1000) / 1000, out);
  *out += ",\"sent_unix_ms\":";
  Num(std::round(s.sent_unix_ms * 1000) / 1000, out);
  *out += ",\"latency_ms\":";
  Num(std::round(s.latency_ms * 1000) / 1000, out);
  *out += ",\"dropped_input\":";
  Int(s.dropped_input, out);
  if (s.pose != nullptr) {
    *out += ",\"root\":";
    Vec3(s.pose->root_translation, out);
    *out += ",\"rotations\":[";
    for (size_t j = 0; j < s.pose->local_rotations.size(); ++j) {
      if (j > 0) *out += ',';
      Quat(s.pose->local_rotations[j], out);
    }
    *out += "],\"positions\":[";
    for (size_t j = 0; j < s.world.size(); ++j) {
      if (j > 0) *out += ',';
      Vec3(s.world[j].translation(), out);
    }
    *out += ']';
  }
  *out += ",\"labels\":{";
  if (s.labels != nullptr) {
    bool first = true;
    for (int k = 0; k < label::kNumClasses; ++k) {
      if (!s.labels->present(k)) continue;
      const label::TrackedLabel& l = s.labels->labels[static_cast<size_t>(k)];
      if (!first) *out += ',';
      first = false;
      *out += '"';
      *out += kLabelNames[k];
      *out += "\":{\"x\":";
      Num(Round(l.position.x, 0.01), out);
      *out += ",\"y\":";
      Num(Round(l.position.y, 0.01), out);
      *out += ",\"state\":\"";
      *out += label::LabelStateName(l.state);
      *out += "\"}";
    }
  }
  *out += "},\"outline\":[";
  if (s.outline != nullptr) {
    for (size_t i = 0; i < s.outline->size(); ++i) {
      if (i > 0) *out += ',';
      Int((*s.outline)[i].x, out);
      *out += ',';
      Int((*s.outline)[i].y, out);
    }
  }
  *out += "]}";
}

void SilhouetteOutline(const cv::Mat& mask, double tolerance_px, int max_points, std::vector<cv::Point>* outline) {
  outline->clear();
  if (mask.empty()) return;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const std::vector<cv::Point>* best = nullptr;
  double best_area = 0;
  for (const auto& c : contours) {
    const double a = cv::contourArea(c);
    if (a > best_area) {
      best_area = a;
      best = &c;
    }
  }
  if (best == nullptr) return;
  std::vector<cv::Point> simple;
  cv::approxPolyDP(*best, simple, tolerance_px, true);
  const size_t step = max_points > 0 && simple.size() > static_cast<size_t>(max_points) ? (simple.size() + static_cast<size_t>(max_points) - 1) / static_cast<size_t>(max_points) : 1;
  for (size_t i = 0; i < simple.size(); i += step) outline->push_back(simple[i]);
}

const char* UnityHumanBoneName(rig::BoneRole role) {
  using R = rig::BoneRole;
  switch (role) {
    case R::kHips: return "Hips";
    case R::kSpine: return "Spine";
    case R::kChest: return "Chest";
    case R::kNeck: return "Neck";
    case R::kHead: return "Head";
    case R::kLeftShoulder: return "LeftUpperArm";
    case R::kLeftElbow: return "LeftLowerArm";
    case R::kLeftWrist: return "LeftHand";
    case R::kRightShoulder: return "RightUpperArm";
    case R::kRightElbow: return "RightLowerArm";
    case R::kRightWrist: return "RightHand";
    case R::kLeftHip: return "LeftUpperLeg";
    case R::kLeftKnee: return "LeftLowerLeg";
    case R::kLeftAnkle: return "LeftFoot";
    case R::kLeftToe: return "LeftToes";
    case R::kRightHip: return "RightUpperLeg";
    case R::kRightKnee: return "RightLowerLeg";
    case R::kRightAnkle: return "RightFoot";
    case R::kRightToe: return "RightToes";
    case R::kHeadTop:
    case R::kLeftHandTip:
    case R::kRightHandTip: return nullptr;
  }
  return nullptr;
}

}  // namespace geomocap::live
