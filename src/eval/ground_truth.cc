#include "geomocap/eval/ground_truth.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace geomocap::eval {
namespace {

using json = nlohmann::json;

// Reads [x, y] finite numbers.
bool ReadPoint(const json& j, ImagePoint* p) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) return false;
  const double x = j[0].get<double>();
  const double y = j[1].get<double>();
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  p->x = static_cast<float>(x);
  p->y = static_cast<float>(y);
  return true;
}

bool ReadInt(const json& j, int* value) {
  if (!j.is_number_integer()) return false;
  const auto v = j.get<long long>();
  if (v < -2147483647LL || v > 2147483647LL) return false;
  *value = static_cast<int>(v);
  return true;
}

// j[key]: `count` [x, y, z] finite numbers, when present and count > 0.
Status ReadPoints3(const json& j, const char* key, const char* per, size_t count, const std::string& where,
                   std::vector<std::array<double, 3>>* out) {
  const auto points = j.find(key);
  if (points == j.end() || count == 0) return Status::Ok();
  if (!points->is_array() || points->size() != count) {
    return DataError(where + "." + key + ": expected " + std::to_string(count) + " [x, y, z] points, one per " + per);
  }
  out->resize(count);
  for (size_t i = 0; i < count; ++i) {
    const json& p = (*points)[i];
    bool ok = p.is_array() && p.size() == 3;
    for (size_t k = 0; ok && k < 3; ++k) {
      ok = p[k].is_number() && std::isfinite(p[k].get<double>());
      if (ok) (*out)[i][k] = p[k].get<double>();
    }
    if (!ok) return DataError(where + "." + key + "[" + std::to_string(i) + "]: expected [x, y, z], finite numbers");
  }
  return Status::Ok();
}

// The strings of doc[key], when present.
Status ReadNames(const json& doc, const char* key, const std::string& name, std::vector<std::string>* out) {
  const auto names = doc.find(key);
  if (names == doc.end()) return Status::Ok();
  if (!names->is_array()) return DataError(name + ": " + key + ": expected an array of strings");
  for (size_t i = 0; i < names->size(); ++i) {
    if (!(*names)[i].is_string()) return DataError(name + ": " + key + "[" + std::to_string(i) + "]: expected a string");
    out->push_back((*names)[i].get<std::string>());
  }
  return Status::Ok();
}

// j[key]: an object with a value for every label that `read` accepts, when present.
template <typename Read>
Status ReadPerLabel(const json& j, const char* key, const std::string& where, const char* expected, bool* present,
                    const Read& read) {
  *present = false;
  const auto field = j.find(key);
  if (field == j.end()) return Status::Ok();
  if (!field->is_object()) return DataError(where + "." + key + ": expected an object");
  for (int k = 0; k < kNumLabels; ++k) {
    const std::string label(kLabelNames[static_cast<size_t>(k)]);
    const auto v = field->find(label);
    if (v == field->end()) return DataError(where + "." + key + "." + label + ": missing");
    if (!read(*v, k)) return DataError(where + "." + key + "." + label + ": expected " + expected);
  }
  *present = true;
  return Status::Ok();
}

Status ParseFrame(const json& j, const std::string& where, size_t num_joints, size_t num_roles, TruthFrame* frame,
                  bool* has_overlap) {
  if (!j.is_object()) return DataError(where + ": expected an object");
  const auto f = j.find("frame");
  if (f == j.end() || !ReadInt(*f, &frame->frame) || frame->frame < 0) {
    return DataError(where + ".frame: expected a non-negative integer");
  }
  const auto tips = j.find("tips");
  if (tips == j.end() || !tips->is_object()) return DataError(where + ".tips: expected an object");
  const auto visible = j.find("visible");
  if (visible == j.end() || !visible->is_object()) return DataError(where + ".visible: expected an object");
  for (int k = 0; k < kNumLabels; ++k) {
    const std::string label(kLabelNames[static_cast<size_t>(k)]);
    const auto t = tips->find(label);
    if (t == tips->end()) return DataError(where + ".tips." + label + ": missing");
    if (!ReadPoint(*t, &frame->tips[static_cast<size_t>(k)])) {
      return DataError(where + ".tips." + label + ": expected [x, y]");
    }
    const auto v = visible->find(label);
    if (v == visible->end()) return DataError(where + ".visible." + label + ": missing");
    if (!v->is_boolean()) return DataError(where + ".visible." + label + ": expected true or false");
    frame->visible[static_cast<size_t>(k)] = v->get<bool>();
  }
  GEOMOCAP_RETURN_IF_ERROR(ReadPerLabel(j, "visible_overlap", where, "true or false", has_overlap, [&](const json& v, int k) {
    if (!v.is_boolean()) return false;
    frame->visible_overlap[static_cast<size_t>(k)] = v.get<bool>();
    return true;
  }));
  if (!*has_overlap) frame->visible_overlap = frame->visible;
  bool has_clearance = false;
  GEOMOCAP_RETURN_IF_ERROR(ReadPerLabel(j, "clearance_px", where, "a non-negative number", &has_clearance, [&](const json& v, int k) {
    if (!v.is_number() || !(v.get<double>() >= 0) || !std::isfinite(v.get<double>())) return false;
    frame->clearance_px[static_cast<size_t>(k)] = v.get<double>();
    return true;
  }));
  if (!has_clearance) frame->clearance_px.fill(std::numeric_limits<double>::quiet_NaN());
  if (const auto h = j.find("body_height_px"); h != j.end()) {
    if (!h->is_number() || !(h->get<double>() > 0) || !std::isfinite(h->get<double>())) {
      return DataError(where + ".body_height_px: expected a positive number");
    }
    frame->body_height_px = h->get<double>();
  }
  if (const auto joints = j.find("joints_2d"); joints != j.end() && num_joints > 0) {
    if (!joints->is_array() || joints->size() != num_joints) {
      return DataError(where + ".joints_2d: expected " + std::to_string(num_joints) + " [x, y] points, one per joint name");
    }
    frame->joints_2d.resize(num_joints);
    for (size_t i = 0; i < num_joints; ++i) {
      if (!ReadPoint((*joints)[i], &frame->joints_2d[i])) {
        return DataError(where + ".joints_2d[" + std::to_string(i) + "]: expected [x, y]");
      }
    }
  }
  GEOMOCAP_RETURN_IF_ERROR(ReadPoints3(j, "joints_3d", "joint name", num_joints, where, &frame->joints_3d));
  GEOMOCAP_RETURN_IF_ERROR(ReadPoints3(j, "roles_3d", "role name", num_roles, where, &frame->roles_3d));
  return Status::Ok();
}

StatusOr<GroundTruth> ParseDocument(const json& doc, const std::string& name) {
  if (!doc.is_object()) return DataError(name + ": expected a JSON object at the top level");
  GroundTruth truth;
  const auto version = doc.find("version");
  int v = 0;
  if (version == doc.end() || !ReadInt(*version, &v)) return DataError(name + ": version: expected an integer");
  if (v != 1 && v != 2) {
    return UnsupportedError(name + ": version: " + std::to_string(v) + " is not supported (expected 1 or 2)");
  }
  truth.version = v;
  truth.visibility = v == 1 ? VisibilityRule::kOverlap : VisibilityRule::kProtrusion;
  if (const auto vis = doc.find("visibility"); vis != doc.end() && v >= 2) {
    if (!vis->is_object()) return DataError(name + ": visibility: expected an object");
    if (const auto rule = vis->find("rule"); rule != vis->end()) {
      if (!rule->is_string() || rule->get<std::string>() != "protrusion") {
        return DataError(name + ": visibility.rule: expected \"protrusion\" (the rule of version 2)");
      }
    }
    if (const auto margin = vis->find("margin"); margin != vis->end()) {
      if (!margin->is_number() || !(margin->get<double>() >= 0 && margin->get<double>() <= 0.5)) {
        return DataError(name + ": visibility.margin: expected a number in [0, 0.5]");
      }
      truth.visibility_margin = margin->get<double>();
    }
  }

  if (const auto view = doc.find("view"); view != doc.end()) {
    if (!view->is_string()) return DataError(name + ": view: expected a string");
    truth.view = view->get<std::string>();
  }
  const auto size = doc.find("image_size");
  if (size == doc.end() || !size->is_array() || size->size() != 2 || !ReadInt((*size)[0], &truth.image_width) ||
      !ReadInt((*size)[1], &truth.image_height) || truth.image_width <= 0 || truth.image_height <= 0) {
    return DataError(name + ": image_size: expected [width, height], positive integers");
  }
  if (const auto rate = doc.find("frame_rate_hz"); rate != doc.end()) {
    if (!rate->is_number() || !(rate->get<double>() > 0) || !std::isfinite(rate->get<double>())) {
      return DataError(name + ": frame_rate_hz: expected a positive number");
    }
    truth.frame_rate_hz = rate->get<double>();
  }
  const auto labels = doc.find("labels");
  if (labels == doc.end() || !labels->is_array() || labels->size() != kNumLabels) {
    return DataError(name + ": labels: expected the five labels head, left_hand, right_hand, left_foot, right_foot");
  }
  for (size_t k = 0; k < kNumLabels; ++k) {
    const json& l = (*labels)[k];
    if (!l.is_string() || l.get<std::string>() != kLabelNames[k]) {
      return DataError(name + ": labels[" + std::to_string(k) + "]: expected \"" + std::string(kLabelNames[k]) +
                       "\" (the order fixes the region bits)");
    }
  }
  GEOMOCAP_RETURN_IF_ERROR(ReadNames(doc, "joint_names", name, &truth.joint_names));
  GEOMOCAP_RETURN_IF_ERROR(ReadNames(doc, "role_names", name, &truth.role_names));
  const auto frames = doc.find("frames");
  if (frames == doc.end() || !frames->is_array()) return DataError(name + ": frames: expected an array");
  if (frames->empty()) return DataError(name + ": frames: empty, nothing to evaluate");
  truth.frames.reserve(frames->size());
  for (size_t i = 0; i < frames->size(); ++i) {
    const std::string where = name + ": frames[" + std::to_string(i) + "]";
    TruthFrame frame;
    bool has_overlap = false;
    GEOMOCAP_RETURN_IF_ERROR(
        ParseFrame((*frames)[i], where, truth.joint_names.size(), truth.role_names.size(), &frame, &has_overlap));
    if (v == 1 && has_overlap) {
      return DataError(where + ".visible_overlap: not a version 1 field (version 1's \"visible\" is the overlap rule)");
    }
    // One answer for the whole file: a file whose frames disagree is an error, not a mix.
    if (i == 0) truth.has_visible_overlap = has_overlap || v == 1;
    if (v == 2 && has_overlap != truth.has_visible_overlap) {
      return DataError(where + ".visible_overlap: " + (has_overlap ? "present" : "missing") +
                       ", unlike frames[0]: every frame or none");
    }
    if (!truth.frames.empty() && frame.frame <= truth.frames.back().frame) {
      return DataError(where + ".frame: " + std::to_string(frame.frame) + " does not follow frame " +
                       std::to_string(truth.frames.back().frame) + ": frames must increase");
    }
    truth.frames.push_back(frame);
  }
  return truth;
}

}  // namespace

const char* VisibilityRuleName(VisibilityRule rule) {
  return rule == VisibilityRule::kOverlap ? "overlap" : "protrusion";
}

int LabelIndex(std::string_view name) {
  for (int k = 0; k < kNumLabels; ++k) {
    if (kLabelNames[static_cast<size_t>(k)] == name) return k;
  }
  return -1;
}

bool RegionMask::Validate() const {
  return width > 0 && height > 0 && bits.size() == static_cast<size_t>(width) * static_cast<size_t>(height);
}

uint8_t RegionMask::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width || y >= height) return 0;
  return bits[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
}

StatusOr<GroundTruth> ParseTruthJson(const std::string& text, const std::string& name) {
  // nlohmann reports syntax errors by exception; none may leave this function.
  try {
    const json doc = json::parse(text);
    return ParseDocument(doc, name);
  } catch (const json::exception& e) {
    return DataError(name + ": not valid JSON: " + e.what());
  }
}

StatusOr<GroundTruth> ReadTruthJson(const std::filesystem::path& view_dir) {
  const std::filesystem::path path = view_dir / "truth.json";
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFoundError("cannot open ground truth '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << file.rdbuf();
  if (file.bad()) return IoError("cannot read ground truth '" + path.string() + "'");
  return ParseTruthJson(buffer.str(), path.string());
}

std::filesystem::path RegionMaskPath(const std::filesystem::path& view_dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "regions_%05d.png", frame);
  return view_dir / "regions" / name;
}

StatusOr<RegionMask> ReadRegionMask(const std::filesystem::path& path, int expected_width, int expected_height) {
  const std::string where = "region mask '" + path.string() + "'";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFoundError(where + ": no such file");
  cv::Mat image;
  try {
    image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return DataError(where + ": cannot decode: " + e.what());
  }
  if (image.empty()) return DataError(where + ": not a readable image file");
  if (image.type() != CV_8UC1) {
    return DataError(where + ": expected an 8-bit single-channel image, found " + std::to_string(image.channels()) +
                     " channel(s) of depth " + std::to_string(image.depth()));
  }
  if (image.cols != expected_width || image.rows != expected_height) {
    return DataError(where + ": size " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                     " differs from truth.json image_size " + std::to_string(expected_width) + "x" +
                     std::to_string(expected_height));
  }
  RegionMask mask;
  mask.width = image.cols;
  mask.height = image.rows;
  mask.bits.resize(static_cast<size_t>(image.cols) * static_cast<size_t>(image.rows));
  constexpr uint8_t kKnownBits = (1u << kNumLabels) - 1u;
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* row = image.ptr<uint8_t>(y);
    for (int x = 0; x < image.cols; ++x) {
      if ((row[x] & ~kKnownBits) != 0) {
        return DataError(where + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has value " +
                         std::to_string(row[x]) + ": only bits 0-4 (the five labels) may be set");
      }
      mask.bits[static_cast<size_t>(y) * static_cast<size_t>(image.cols) + static_cast<size_t>(x)] = row[x];
    }
  }
  return mask;
}

}  // namespace geomocap::eval
