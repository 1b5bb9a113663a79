// Tracking profiles as data (rigs/profiles/*.json). Strict: every field present, the right type,
// in range; unknown keys are errors too, so that a misspelt field never silently falls back to a
// default.
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "geomocap/label/bayes.h"

namespace geomocap::label {
namespace {

using json = nlohmann::json;

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  Status Error(const std::string& field, const std::string& why) const {
    return InvalidArgumentError(name_ + ": " + field + ": " + why);
  }

  Status Keys(const json& object, const std::string& field, const std::set<std::string>& allowed) const {
    if (!object.is_object()) return Error(field.empty() ? "(top level)" : field, "expected an object");
    for (const auto& [key, value] : object.items()) {
      if (!allowed.count(key)) return Error(Join(field, key), "unknown field");
    }
    for (const std::string& key : allowed) {
      if (!object.contains(key)) return Error(Join(field, key), "missing");
    }
    return Status::Ok();
  }

  Status Number(const json& object, const std::string& field, const std::string& key, double* out) const {
    const json& v = object.at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) return Error(Join(field, key), "expected a finite number");
    *out = v.get<double>();
    return Status::Ok();
  }

  // Two numbers in silhouette heights: spreads (`positive`) in [kMinSpread, kMaxExtent], places
  // in [-kMaxExtent, kMaxExtent]. A spread of 1e-300 makes every prior map zero, one of 1e300
  // makes it flat: finite, and no profile.
  Status Pair(const json& object, const std::string& field, const std::string& key, bool positive,
              std::array<double, 2>* out) const {
    const json& v = object.at(key);
    const char* what = positive ? "expected two positive numbers in [0.001, 10] (silhouette heights)"
                                : "expected two finite numbers in [-10, 10] (silhouette heights)";
    if (!v.is_array() || v.size() != 2) return Error(Join(field, key), what);
    for (size_t i = 0; i < 2; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) return Error(Join(field, key), what);
      (*out)[i] = v[i].get<double>();
      const double lo = positive ? kMinSpread : -kMaxExtent;
      if (!((*out)[i] >= lo && (*out)[i] <= kMaxExtent)) return Error(Join(field, key), what);
    }
    return Status::Ok();
  }

  static constexpr double kMinSpread = 1e-3, kMaxExtent = 10;

  static std::string Join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

 private:
  std::string name_;
};

int ClassIndex(const std::string& name) {
  for (int k = 0; k < kNumClasses; ++k) {
    if (kExtremityNames[static_cast<size_t>(k)] == name) return k;
  }
  return -1;
}

}  // namespace

StatusOr<TrackingProfile> ParseProfileJson(const std::string& text, const std::string& name) {
  const Reader r(name);
  const json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return r.Error("(file)", "not valid JSON");
  TrackingProfile p;
  try {
    GEOMOCAP_RETURN_IF_ERROR(
        r.Keys(doc, "", {"version", "name", "description", "classes", "order", "gating", "detection", "margin"}));
    if (!doc["version"].is_number_integer() || doc["version"].get<long>() != 1) {
      return r.Error("version", "expected 1 (the profile format this build reads)");
    }
    if (!doc["name"].is_string()) return r.Error("name", "expected a string");
    if (!doc["description"].is_string()) return r.Error("description", "expected a string");
    p.name = doc["name"].get<std::string>();
    p.description = doc["description"].get<std::string>();
    const json& classes = doc["classes"];
    std::set<std::string> names;
    for (std::string_view n : kExtremityNames) names.insert(std::string(n));
    GEOMOCAP_RETURN_IF_ERROR(r.Keys(classes, "classes", names));
    for (int k = 0; k < kNumClasses; ++k) {
      const std::string field = "classes." + std::string(kExtremityNames[static_cast<size_t>(k)]);
      const json& c = classes[std::string(kExtremityNames[static_cast<size_t>(k)])];
      GEOMOCAP_RETURN_IF_ERROR(
          r.Keys(c, field, {"enabled", "prior", "walk_sigma", "map_centre", "map_sigma", "shoulder", "reach", "cone_deg"}));
      ClassProfile& cp = p.classes[static_cast<size_t>(k)];
      if (!c["enabled"].is_boolean()) return r.Error(field + ".enabled", "expected true or false");
      cp.enabled = c["enabled"].get<bool>();
      GEOMOCAP_RETURN_IF_ERROR(r.Number(c, field, "prior", &cp.prior));
      if (!(cp.prior > 0 && cp.prior <= 1)) return r.Error(field + ".prior", "expected a number in (0, 1]");
      GEOMOCAP_RETURN_IF_ERROR(r.Pair(c, field, "walk_sigma", true, &cp.walk_sigma));
      GEOMOCAP_RETURN_IF_ERROR(r.Pair(c, field, "map_centre", false, &cp.map_centre));
      GEOMOCAP_RETURN_IF_ERROR(r.Pair(c, field, "map_sigma", true, &cp.map_sigma));
      GEOMOCAP_RETURN_IF_ERROR(r.Pair(c, field, "shoulder", false, &cp.shoulder));
      GEOMOCAP_RETURN_IF_ERROR(r.Number(c, field, "reach", &cp.reach));
      if (cp.reach < 0 || cp.reach > 10) return r.Error(field + ".reach", "expected a number in [0, 10] (silhouette heights)");
      GEOMOCAP_RETURN_IF_ERROR(r.Number(c, field, "cone_deg", &cp.cone_deg));
      if (cp.cone_deg < 0 || cp.cone_deg > 360) return r.Error(field + ".cone_deg", "expected degrees in [0, 360]");
    }
    const json& order = doc["order"];
    if (!order.is_array() || order.size() != static_cast<size_t>(kNumClasses)) {
      return r.Error("order", "expected the five class names, most reliable first");
    }
    std::set<int> seen;
    for (size_t i = 0; i < order.size(); ++i) {
      const int k = order[i].is_string() ? ClassIndex(order[i].get<std::string>()) : -1;
      if (k < 0 || !seen.insert(k).second) return r.Error("order", "expected the five class names, each once");
      p.order[i] = k;
    }
    const json& gating = doc["gating"];
    GEOMOCAP_RETURN_IF_ERROR(r.Keys(gating, "gating", {"hard", "soft", "soft_intensity"}));
    GEOMOCAP_RETURN_IF_ERROR(r.Number(gating, "gating", "hard", &p.gate_hard));
    GEOMOCAP_RETURN_IF_ERROR(r.Number(gating, "gating", "soft", &p.gate_soft));
    GEOMOCAP_RETURN_IF_ERROR(r.Number(gating, "gating", "soft_intensity", &p.soft_intensity));
    const json& detection = doc["detection"];
    GEOMOCAP_RETURN_IF_ERROR(r.Keys(detection, "detection", {"m_a", "m_b", "delta_2"}));
    GEOMOCAP_RETURN_IF_ERROR(r.Number(detection, "detection", "m_a", &p.m_a));
    GEOMOCAP_RETURN_IF_ERROR(r.Number(detection, "detection", "m_b", &p.m_b));
    GEOMOCAP_RETURN_IF_ERROR(r.Number(detection, "detection", "delta_2", &p.delta_2));
    GEOMOCAP_RETURN_IF_ERROR(r.Number(doc, "", "margin", &p.margin));
  } catch (const std::exception& e) {  // nlohmann_json errors never cross the API
    return r.Error("(file)", e.what());
  }
  std::string why;
  if (!p.IsValid(&why)) return InvalidArgumentError(name + ": " + why);
  return p;
}

StatusOr<TrackingProfile> LoadProfileJson(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("profile '" + path.string() + "': cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseProfileJson(text.str(), path.string());
}

std::string ProfileToJson(const TrackingProfile& p) {
  json classes = json::object();
  for (int k = 0; k < kNumClasses; ++k) {
    const ClassProfile& c = p.classes[static_cast<size_t>(k)];
    classes[std::string(kExtremityNames[static_cast<size_t>(k)])] = {
        {"enabled", c.enabled},       {"prior", c.prior},         {"walk_sigma", c.walk_sigma},
        {"map_centre", c.map_centre}, {"map_sigma", c.map_sigma}, {"shoulder", c.shoulder},
        {"reach", c.reach},           {"cone_deg", c.cone_deg}};
  }
  json order = json::array();
  for (int k : p.order) order.push_back(std::string(kExtremityNames[static_cast<size_t>(k)]));
  const json doc = {{"version", 1},
                    {"name", p.name},
                    {"description", p.description},
                    {"classes", classes},
                    {"order", order},
                    {"gating", {{"hard", p.gate_hard}, {"soft", p.gate_soft}, {"soft_intensity", p.soft_intensity}}},
                    {"detection", {{"m_a", p.m_a}, {"m_b", p.m_b}, {"delta_2", p.delta_2}}},
                    {"margin", p.margin}};
  return doc.dump(2) + "\n";
}

TrackingProfile DefaultProfile() {
  // Proportions of the vitruvian model (thesis Fig. 3.4), in silhouette heights h from the CoG
  // (h / 2 above the floor): shoulders 0.26 h above it and 0.12 h to each side, arms 3h/7.
  TrackingProfile p;
  p.name = "biped_standing";
  p.description = "A person standing, walking or dancing, seen from the front (thesis 3.3.1, Fig. 3.4-3.7)";
  ClassProfile& head = p.classes[0];
  head.prior = 1.0;
  head.walk_sigma = {0.04, 0.04};
  head.map_centre = {0, -0.03};
  head.map_sigma = {0.08, 0.08};
  // The thesis's phi = pi / 8 (22.5 degrees) presumes a steady torso axis; ours, from the eroded
  // silhouette, tilts with a raised leg or arm, and 60 degrees scored best (docs/ACCURACY.md).
  head.cone_deg = 60;
  for (int k : {1, 2}) {
    ClassProfile& hand = p.classes[static_cast<size_t>(k)];
    const double side = k == 1 ? 1 : -1;  // the left hand is on the image's right
    hand.prior = 0.7;
    hand.walk_sigma = {0.08, 0.08};
    hand.map_centre = {side * 0.3, 0.05};
    hand.map_sigma = {0.3, 0.3};
    hand.shoulder = {side * 0.12, 0.26};
    hand.reach = 0.5;  // the thesis's 3h/7 cut off hands hanging beside the hips (docs/ACCURACY.md)
  }
  for (int k : {3, 4}) {
    ClassProfile& foot = p.classes[static_cast<size_t>(k)];
    const double side = k == 3 ? 1 : -1;
    foot.prior = 0.85;
    foot.walk_sigma = {0.05, 0.04};
    foot.map_centre = {side * 0.1, -0.45};
    foot.map_sigma = {0.2, 0.15};
    foot.reach = 1.3;  // x CoG_down: spread legs reach farther from the CoG than straight down
  }
  return p;
}

}  // namespace geomocap::label
