#include "geomocap/rig/rig_json.h"

#include <cmath>
#include <fstream>
#include <cstdio>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace geomocap::rig {
namespace {

using nlohmann::json;

StatusOr<std::string> ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return IoError(path.string() + ": read failed");
  return ss.str();
}

StatusOr<json> Parse(std::string_view text, const std::string& name) {
  json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return DataError(name + ": not valid JSON");
  if (!doc.is_object()) return DataError(name + ": the top level must be an object");
  return doc;
}

Status ReadVersion(const json& doc, const std::string& name, int* version) {
  const auto it = doc.find("version");
  if (it == doc.end()) return DataError(name + ": missing \"version\"");
  if (!it->is_number_integer() || it->get<int>() != 1)
    return DataError(name + ": \"version\" must be the integer 1 (the only version this build reads)");
  *version = 1;
  return Status::Ok();
}

Status ReadNumber(const json& v, const std::string& where, double* out) {
  if (!v.is_number()) return DataError(where + ": expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) return DataError(where + ": not a finite number");
  *out = d;
  return Status::Ok();
}

// The largest offset component a rig file may hold, in standing heights (rigs/README.md).
constexpr double kMaxOffset = 10;
// The shortest bone, in standing heights: a tenth of a millimetre on a person.
constexpr double kMinBoneLength = 1e-4;

std::string FormatNumber(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

Status ReadVector3(const json& v, const std::string& where, Eigen::Vector3d* out) {
  if (!v.is_array() || v.size() != 3) return DataError(where + ": expected an array of 3 numbers");
  for (int i = 0; i < 3; ++i)
    GEOMOCAP_RETURN_IF_ERROR(ReadNumber(v[static_cast<size_t>(i)], where + "[" + std::to_string(i) + "]", &(*out)[i]));
  return Status::Ok();
}

// {x, y, z: [min, max]} degrees; an absent axis keeps its value in `limits`.
Status ReadLimits(const json& l, const std::string& where, JointLimits* limits) {
  if (!l.is_object()) return DataError(where + ": expected an object {x, y, z}");
  for (const auto& [key, value] : l.items()) {
    if (key != "x" && key != "y" && key != "z") return DataError(where + "." + key + ": unknown axis (x, y or z)");
  }
  for (int axis = 0; axis < 3; ++axis) {
    const char* key = axis == 0 ? "x" : axis == 1 ? "y" : "z";
    const auto a = l.find(key);
    if (a == l.end()) continue;
    const std::string w = where + "." + key;
    if (!a->is_array() || a->size() != 2) return DataError(w + ": expected [min, max]");
    GEOMOCAP_RETURN_IF_ERROR(ReadNumber((*a)[0], w + "[0]", &limits->min_deg[axis]));
    GEOMOCAP_RETURN_IF_ERROR(ReadNumber((*a)[1], w + "[1]", &limits->max_deg[axis]));
    if (limits->min_deg[axis] > limits->max_deg[axis]) return DataError(w + ": min > max");
    if (limits->min_deg[axis] < -360 || limits->max_deg[axis] > 360) return DataError(w + ": outside [-360, 360] degrees");
  }
  return Status::Ok();
}

StatusOr<RigDefinition> ParseRigDoc(const json& doc, const std::string& name) {
  RigDefinition rig;
  GEOMOCAP_RETURN_IF_ERROR(ReadVersion(doc, name, &rig.version));
  if (const auto it = doc.find("name"); it != doc.end()) {
    if (!it->is_string()) return DataError(name + ": \"name\" must be a string");
    rig.name = it->get<std::string>();
  }
  const auto joints = doc.find("joints");
  if (joints == doc.end() || !joints->is_array() || joints->empty())
    return DataError(name + ": \"joints\" must be a non-empty array");
  if (joints->size() > static_cast<size_t>(kMaxSkeletonJoints)) {
    return DataError(name + ": " + std::to_string(joints->size()) + " joints, more than the " + std::to_string(kMaxSkeletonJoints) +
                     " any skeleton file may hold (rigs/README.md)");
  }
  std::map<std::string, int> index;
  std::vector<int> depth;  // the root is depth 1
  for (size_t k = 0; k < joints->size(); ++k) {
    const json& j = (*joints)[k];
    std::string where = name + ": joints[" + std::to_string(k) + "]";
    if (!j.is_object()) return DataError(where + ": expected an object");
    const auto n = j.find("name");
    if (n == j.end() || !n->is_string() || n->get<std::string>().empty())
      return DataError(where + ".name: missing or not a non-empty string");
    Joint joint;
    joint.name = n->get<std::string>();
    where += " '" + joint.name + "'";
    if (index.count(joint.name)) return DataError(where + ".name: duplicate joint name");
    const auto p = j.find("parent");
    if (p == j.end()) return DataError(where + ".parent: missing (null for the root)");
    if (p->is_null()) {
      if (k != 0) return DataError(where + ".parent: only the first joint may be the root (null parent)");
    } else {
      if (!p->is_string()) return DataError(where + ".parent: expected a joint name or null");
      const auto found = index.find(p->get<std::string>());
      if (found == index.end())
        return DataError(where + ".parent: unknown joint '" + p->get<std::string>() +
                         "' (parents must be listed before their children, so cycles cannot occur)");
      if (k == 0) return DataError(where + ".parent: the first joint must be the root (null parent)");
      joint.parent = found->second;
    }
    depth.push_back(joint.parent < 0 ? 1 : depth[static_cast<size_t>(joint.parent)] + 1);
    if (depth.back() > kMaxSkeletonDepth) {
      return DataError(where + ".parent: nested deeper than the " + std::to_string(kMaxSkeletonDepth) +
                       " levels any skeleton file may hold (rigs/README.md)");
    }
    const auto off = j.find("offset");
    if (off == j.end()) return DataError(where + ".offset: missing");
    GEOMOCAP_RETURN_IF_ERROR(ReadVector3(*off, where + ".offset", &joint.rest_offset));
    // Offsets are fractions of the standing height: a bone longer than the body is a typo or a
    // file in other units, and values near the double range overflow the pose arithmetic
    // (the IK then fails every frame and the clip stays in the rest pose).
    if (joint.rest_offset.cwiseAbs().maxCoeff() > kMaxOffset) {
      return DataError(where + ".offset: " + std::to_string(joint.rest_offset.cwiseAbs().maxCoeff()) +
                       " is beyond the plausible +-" + std::to_string(static_cast<int>(kMaxOffset)) +
                       " (offsets are fractions of the standing height)");
    }
    // A bone of no length has no direction: the IK cannot turn it toward anything, and the
    // joints below it sit on its parent (a typo, or a helper joint a rig file does not need).
    if (joint.parent >= 0 && joint.rest_offset.norm() < kMinBoneLength) {
      return DataError(where + ".offset: a zero-length bone (the joint sits on its parent '" +
                       (*joints)[static_cast<size_t>(joint.parent)]["name"].get<std::string>() + "'); bones must be at least " +
                       FormatNumber(kMinBoneLength) + " standing heights long");
    }
    if (const auto o = j.find("rotation_order"); o != j.end()) {
      if (!o->is_string() || !ParseRotationOrder(o->get<std::string>(), &joint.rotation_order))
        return DataError(where + ".rotation_order: expected one of XYZ, XZY, YXZ, YZX, ZXY, ZYX");
    }
    if (const auto e = j.find("end_site"); e != j.end()) {
      Eigen::Vector3d end;
      GEOMOCAP_RETURN_IF_ERROR(ReadVector3(*e, where + ".end_site", &end));
      joint.end_site = end;
    }
    JointLimits limits;
    if (const auto l = j.find("limits_deg"); l != j.end()) GEOMOCAP_RETURN_IF_ERROR(ReadLimits(*l, where + ".limits_deg", &limits));
    double stiffness = 1;
    if (const auto st = j.find("stiffness"); st != j.end()) {
      GEOMOCAP_RETURN_IF_ERROR(ReadNumber(*st, where + ".stiffness", &stiffness));
      if (stiffness < 0) return DataError(where + ".stiffness: must be >= 0");
    }
    index[joint.name] = static_cast<int>(k);
    rig.skeleton.joints.push_back(std::move(joint));
    rig.limits.push_back(limits);
    rig.stiffness.push_back(stiffness);
  }
  const Status valid = rig.skeleton.Validate();
  if (!valid.ok()) return DataError(name + ": " + valid.message());
  return rig;
}

constexpr const char* kRoleNames[kNumBoneRoles] = {
    "hips", "spine", "chest", "neck", "head", "head_top",
    "left_shoulder", "left_elbow", "left_wrist", "left_hand_tip",
    "right_shoulder", "right_elbow", "right_wrist", "right_hand_tip",
    "left_hip", "left_knee", "left_ankle", "left_toe",
    "right_hip", "right_knee", "right_ankle", "right_toe"};

StatusOr<Eigen::Vector3d> ParseAxis(const json& v, const std::string& where) {
  if (!v.is_string()) return DataError(where + ": expected \"+X\", \"-X\", \"+Y\", \"-Y\", \"+Z\" or \"-Z\"");
  const std::string s = v.get<std::string>();
  if (s.size() != 2 || (s[0] != '+' && s[0] != '-'))
    return DataError(where + ": expected \"+X\", \"-X\", \"+Y\", \"-Y\", \"+Z\" or \"-Z\", got \"" + s + "\"");
  const double sign = s[0] == '-' ? -1.0 : 1.0;
  switch (s[1]) {
    case 'X': return Eigen::Vector3d(sign * Eigen::Vector3d::UnitX());
    case 'Y': return Eigen::Vector3d(sign * Eigen::Vector3d::UnitY());
    case 'Z': return Eigen::Vector3d(sign * Eigen::Vector3d::UnitZ());
    default: return DataError(where + ": unknown axis \"" + s + "\"");
  }
}

StatusOr<BoneMap> ParseMapDoc(const json& doc, const std::string& name) {
  BoneMap map;
  GEOMOCAP_RETURN_IF_ERROR(ReadVersion(doc, name, &map.version));
  if (const auto it = doc.find("name"); it != doc.end()) {
    if (!it->is_string()) return DataError(name + ": \"name\" must be a string");
    map.name = it->get<std::string>();
  }
  if (const auto it = doc.find("up"); it != doc.end()) {
    GEOMOCAP_ASSIGN_OR_RETURN(map.up, ParseAxis(*it, name + ": up"));
  }
  if (const auto it = doc.find("forward"); it != doc.end()) {
    GEOMOCAP_ASSIGN_OR_RETURN(map.forward, ParseAxis(*it, name + ": forward"));
  }
  if (std::abs(map.up.dot(map.forward)) > 0.5) return DataError(name + ": \"up\" and \"forward\" must be different axes");
  const auto roles = doc.find("roles");
  if (roles == doc.end() || !roles->is_object()) return DataError(name + ": \"roles\" must be an object");
  for (int r = 0; r < kNumBoneRoles; ++r) {
    const std::string where = name + ": roles." + kRoleNames[r];
    const auto it = roles->find(kRoleNames[r]);
    if (it == roles->end()) return DataError(where + ": missing");
    auto& candidates = map.roles[static_cast<size_t>(r)];
    const json list = it->is_array() ? *it : json::array({*it});
    if (list.empty()) return DataError(where + ": empty list of candidates");
    for (size_t c = 0; c < list.size(); ++c) {
      const json& v = list[c];
      BonePoint p;
      if (v.is_string()) {
        p.joint = v.get<std::string>();
      } else if (v.is_object() && v.contains("end_site") && v["end_site"].is_string()) {
        p.joint = v["end_site"].get<std::string>();
        p.end_site = true;
      } else {
        return DataError(where + ": expected a joint name, {\"end_site\": \"<joint>\"} or a list of those");
      }
      if (p.joint.empty()) return DataError(where + ": empty joint name");
      candidates.push_back(std::move(p));
    }
  }
  for (const auto& [key, value] : roles->items()) {
    bool known = false;
    for (const char* n : kRoleNames) known |= key == n;
    if (!known) return DataError(name + ": roles." + key + ": unknown role");
  }
  return map;
}

}  // namespace

StatusOr<RigDefinition> ParseRigJson(std::string_view text, const std::string& name) {
  try {
    GEOMOCAP_ASSIGN_OR_RETURN(json doc, Parse(text, name));
    return ParseRigDoc(doc, name);
  } catch (const std::exception& e) {  // nlohmann_json errors never cross the API
    return DataError(name + ": " + e.what());
  }
}

StatusOr<RigDefinition> LoadRigJson(const std::filesystem::path& path) {
  GEOMOCAP_ASSIGN_OR_RETURN(std::string text, ReadText(path));
  return ParseRigJson(text, path.string());
}

const char* BoneRoleName(BoneRole role) { return kRoleNames[static_cast<int>(role)]; }

StatusOr<BoneMap> ParseBoneMapJson(std::string_view text, const std::string& name) {
  try {
    GEOMOCAP_ASSIGN_OR_RETURN(json doc, Parse(text, name));
    return ParseMapDoc(doc, name);
  } catch (const std::exception& e) {
    return DataError(name + ": " + e.what());
  }
}

StatusOr<BoneMap> LoadBoneMapJson(const std::filesystem::path& path) {
  GEOMOCAP_ASSIGN_OR_RETURN(std::string text, ReadText(path));
  return ParseBoneMapJson(text, path.string());
}

StatusOr<ResolvedBoneMap> ResolveBoneMap(const BoneMap& map, const Skeleton& skeleton) {
  ResolvedBoneMap out;
  for (int r = 0; r < kNumBoneRoles; ++r) {
    const std::string where = "bone map '" + map.name + "': roles." + kRoleNames[r];
    std::string tried;
    bool found = false;
    for (const BonePoint& p : map.roles[static_cast<size_t>(r)]) {
      const int j = skeleton.FindJoint(p.joint);
      if (j < 0) {
        tried += (tried.empty() ? "'" : ", '") + p.joint + "'";
        continue;
      }
      if (p.end_site && !skeleton.joints[static_cast<size_t>(j)].end_site)
        return DataError(where + ": joint '" + p.joint + "' has no End Site");
      out[static_cast<size_t>(r)] = {j, p.end_site};
      found = true;
      break;
    }
    if (!found) return NotFoundError(where + ": the skeleton has no joint " + tried);
  }
  // A joint may stand for several roles of one limb or of the trunk (a rig without toes maps
  // the toe to the ankle), never for roles of two: the left and the right knee on one joint
  // make every pose of that leg the other's, a garbage clip rather than an error.
  auto group = [](int role) { return role < 6 ? 0 : 1 + (role - 6) / 4; };  // trunk, left/right arm, left/right leg
  for (int a = 0; a < kNumBoneRoles; ++a) {
    for (int b = a + 1; b < kNumBoneRoles; ++b) {
      const auto& pa = out[static_cast<size_t>(a)];
      const auto& pb = out[static_cast<size_t>(b)];
      if (group(a) == group(b) || pa.joint != pb.joint || pa.end_site != pb.end_site) continue;
      return DataError("bone map '" + map.name + "': roles." + kRoleNames[a] + " and roles." + kRoleNames[b] + " are one joint '" +
                       skeleton.joints[static_cast<size_t>(pa.joint)].name + "'" + (pa.end_site ? " (its End Site)" : "") +
                       ": a joint cannot stand for two limbs");
    }
  }
  return out;
}

Status ApplyLimitsJson(std::string_view text, const std::string& name, RigDefinition* rig) {
  GEOMOCAP_ASSIGN_OR_RETURN(const json doc, Parse(text, name));
  int version = 0;
  GEOMOCAP_RETURN_IF_ERROR(ReadVersion(doc, name, &version));
  const auto joints = doc.find("joints");
  if (joints == doc.end() || !joints->is_object()) return DataError(name + ": joints: expected an object {joint name: {x, y, z}}");
  // Validate everything before changing anything: a bad table leaves the rig as it was.
  std::vector<JointLimits> limits = rig->limits;
  for (const auto& [joint, value] : joints->items()) {
    const int j = rig->skeleton.FindJoint(joint);
    if (j < 0) return DataError(name + ": joints." + joint + ": no such joint in rig '" + rig->name + "'");
    GEOMOCAP_RETURN_IF_ERROR(ReadLimits(value, name + ": joints." + joint, &limits[static_cast<size_t>(j)]));
  }
  rig->limits = std::move(limits);
  return Status::Ok();
}

Status ApplyLimitsJsonFile(const std::filesystem::path& path, RigDefinition* rig) {
  GEOMOCAP_ASSIGN_OR_RETURN(const std::string text, ReadText(path));
  return ApplyLimitsJson(text, path.filename().string(), rig);
}

Eigen::Vector3d RolePosition(const Skeleton& s, std::span<const Eigen::Isometry3d> world, const ResolvedBonePoint& p) {
  const Eigen::Isometry3d& w = world[static_cast<size_t>(p.joint)];
  const std::optional<Eigen::Vector3d>& site = s.joints[static_cast<size_t>(p.joint)].end_site;
  return p.end_site && site ? Eigen::Vector3d(w * *site) : Eigen::Vector3d(w.translation());
}

}  // namespace geomocap::rig
