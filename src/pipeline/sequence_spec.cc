#include "geomocap/pipeline/sequence_spec.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>


namespace geomocap::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

bool ValidName(const std::string& name) {
  return !name.empty() && name.size() <= 128 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.';
  }) && name != "." && name != "..";
}

fs::path Resolve(const fs::path& base, const std::string& p) {
  const fs::path path(p);
  return path.is_absolute() || base.empty() ? path : base / path;
}

// Reads typed fields with messages naming "<manifest>: <where>.<key>".
class Reader {
 public:
  Reader(const json& object, std::string where) : object_(object), where_(std::move(where)) {}

  bool Has(const char* key) const { return object_.contains(key); }
  std::string Where(const char* key) const { return where_.empty() ? key : where_ + "." + key; }

  Status String(const char* key, std::string* out) const {
    if (!Has(key)) return Status::Ok();
    if (!object_[key].is_string()) return DataError(Where(key) + ": expected a string");
    *out = object_[key].get<std::string>();
    return Status::Ok();
  }
  Status Number(const char* key, double lo, double hi, double* out) const {
    if (!Has(key)) return Status::Ok();
    if (!object_[key].is_number()) return DataError(Where(key) + ": expected a number");
    const double v = object_[key].get<double>();
    if (!(v >= lo && v <= hi)) {
      return DataError(Where(key) + ": " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    }
    *out = v;
    return Status::Ok();
  }
  Status Integer(const char* key, long lo, long hi, long* out) const {
    if (!Has(key)) return Status::Ok();
    if (!object_[key].is_number_integer()) return DataError(Where(key) + ": expected an integer");
    const long v = object_[key].get<long>();
    if (v < lo || v > hi) {
      return DataError(Where(key) + ": " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    }
    *out = v;
    return Status::Ok();
  }
  Status Bool(const char* key, bool* out) const {
    if (!Has(key)) return Status::Ok();
    if (!object_[key].is_boolean()) return DataError(Where(key) + ": expected true or false");
    *out = object_[key].get<bool>();
    return Status::Ok();
  }
  Status Unknown(const std::set<std::string>& known) const {
    for (const auto& [key, value] : object_.items()) {
      if (known.count(key) == 0) return DataError(Where(key.c_str()) + ": unknown key");
    }
    return Status::Ok();
  }

 private:
  const json& object_;
  std::string where_;
};

Status ParseNoise(const json& j, const std::string& where, synth::NoiseOptions* noise) {
  if (!j.is_object()) return DataError(where + ": expected an object");
  const Reader r(j, where);
  GEOMOCAP_RETURN_IF_ERROR(r.Unknown({"shadow", "blocks", "speckle", "fragment"}));
  GEOMOCAP_RETURN_IF_ERROR(r.Number("shadow", 0, 1, &noise->shadow.strength));
  GEOMOCAP_RETURN_IF_ERROR(r.Number("blocks", 0, 1, &noise->blocks.strength));
  GEOMOCAP_RETURN_IF_ERROR(r.Number("speckle", 0, 1, &noise->speckle.strength));
  GEOMOCAP_RETURN_IF_ERROR(r.Number("fragment", 0, 1, &noise->fragment.strength));
  return Status::Ok();
}

// A named choice: `parse` turns the string into the value; the message lists `choices`.
template <typename T>
Status Choice(const Reader& r, const char* key, bool (*parse)(const std::string&, T*), const char* choices, T* out) {
  std::string text;
  GEOMOCAP_RETURN_IF_ERROR(r.String(key, &text));
  if (r.Has(key) && !parse(text, out)) return DataError(r.Where(key) + ": '" + text + "' is not " + choices);
  return Status::Ok();
}

Status ParseGarmentObject(const json& j, const std::string& where, synth::Garment* g) {
  if (!j.is_object()) return DataError(where + ": expected an object");
  const Reader r(j, where);
  GEOMOCAP_RETURN_IF_ERROR(r.Unknown({"colour", "pattern", "camouflage_toward", "camouflage"}));
  GEOMOCAP_RETURN_IF_ERROR(r.Number("camouflage", 0, 1, &g->camouflage));
  std::string colour;
  GEOMOCAP_RETURN_IF_ERROR(r.String("colour", &colour));
  if (!colour.empty() && colour != "auto") {
    if (!synth::ParseColour(colour, &g->bgr)) {
      return DataError(r.Where("colour") + ": '" + colour + "' is not auto, #rrggbb or one of " + synth::ColourNames());
    }
    g->auto_colour = false;
  }
  GEOMOCAP_RETURN_IF_ERROR(Choice(r, "pattern", synth::ParsePattern, "auto, plain, stripes, checks or diagonal", &g->pattern));
  return Choice(r, "camouflage_toward", synth::ParseBackdrop, "auto, wall or floor", &g->camouflage_toward);
}

// The "appearance" object (bench/segmentation_hard/README.md lists every key).
Status ParseAppearance(const json& j, const std::string& where, synth::AppearanceOptions* a) {
  if (!j.is_object()) return DataError(where + ": expected an object");
  const Reader r(j, where);
  GEOMOCAP_RETURN_IF_ERROR(r.Unknown({"wall", "floor", "wall_objects", "floor_tile_px", "wall_texture_px", "skin", "sleeves",
                                      "shirt", "trousers", "shoes", "hair", "camouflage", "skin_camouflage", "shading",
                                      "pattern_period_px", "sensor_noise", "drift", "shadow", "shake_px"}));
  GEOMOCAP_RETURN_IF_ERROR(Choice(r, "wall", synth::ParseWallPreset, "muted, beige, grey or white", &a->wall));
  GEOMOCAP_RETURN_IF_ERROR(Choice(r, "floor", synth::ParseFloorPreset, "tiles, light, wood or grey", &a->floor));
  long objects = a->wall_objects, tile = a->floor_tile_px, texture = a->wall_texture_px, period = a->pattern_period_px;
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("wall_objects", 0, 12, &objects));
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("floor_tile_px", 2, 4096, &tile));
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("wall_texture_px", 1, 4096, &texture));
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("pattern_period_px", 2, 1024, &period));
  a->wall_objects = static_cast<int>(objects);
  a->floor_tile_px = static_cast<int>(tile);
  a->wall_texture_px = static_cast<int>(texture);
  a->pattern_period_px = static_cast<int>(period);
  GEOMOCAP_RETURN_IF_ERROR(Choice(r, "skin", synth::ParseSkinTone, "none, light, medium, tan, brown or dark", &a->skin));
  std::string sleeves;
  GEOMOCAP_RETURN_IF_ERROR(r.String("sleeves", &sleeves));
  if (r.Has("sleeves") && sleeves != "short" && sleeves != "long") {
    return DataError(r.Where("sleeves") + ": '" + sleeves + "' is not short or long");
  }
  if (r.Has("sleeves")) a->long_sleeves = sleeves == "long";
  const std::pair<const char*, synth::Garment*> garments[] = {{"shirt", &a->shirt}, {"trousers", &a->trousers}, {"shoes", &a->shoes}};
  for (const auto& [key, garment] : garments) {
    if (!r.Has(key)) continue;
    if (a->skin == synth::SkinTone::kNone) {
      return DataError(r.Where(key) + ": clothes need a dressed person (appearance.skin: light, medium, tan, brown or dark)");
    }
    GEOMOCAP_RETURN_IF_ERROR(ParseGarmentObject(j[key], r.Where(key), garment));
  }
  if (r.Has("hair")) {
    if (a->skin == synth::SkinTone::kNone) return DataError(r.Where("hair") + ": needs a dressed person (appearance.skin)");
    if (j["hair"].is_string() && j["hair"].get<std::string>() == "none") {
      a->bald = true;
    } else if (!j["hair"].is_object()) {
      return DataError(r.Where("hair") + ": expected \"none\" or an object like the clothes'");
    } else {
      GEOMOCAP_RETURN_IF_ERROR(ParseGarmentObject(j["hair"], r.Where("hair"), &a->hair));
    }
  }
  GEOMOCAP_RETURN_IF_ERROR(r.Number("camouflage", 0, 1, &a->camouflage));
  GEOMOCAP_RETURN_IF_ERROR(r.Number("skin_camouflage", 0, 1, &a->skin_camouflage));
  GEOMOCAP_RETURN_IF_ERROR(r.Number("shading", 0, 1, &a->shading));
  if (r.Has("camouflage") && a->camouflage > 0 && a->skin == synth::SkinTone::kNone) {
    return DataError(r.Where("camouflage") + ": needs a dressed person (appearance.skin)");
  }
  GEOMOCAP_RETURN_IF_ERROR(r.Number("sensor_noise", 0, 100, &a->noise_sigma));
  GEOMOCAP_RETURN_IF_ERROR(r.Number("shake_px", 0, 20, &a->shake_px));
  if (r.Has("drift")) {
    const json& d = j["drift"];
    if (!d.is_object()) return DataError(r.Where("drift") + ": expected an object");
    const Reader dr(d, r.Where("drift"));
    GEOMOCAP_RETURN_IF_ERROR(dr.Unknown({"amplitude", "period_frames", "rate_per_s", "shape", "gain_min", "gain_max", "gradient",
                                         "gradient_turn_deg_per_s"}));
    GEOMOCAP_RETURN_IF_ERROR(dr.Number("amplitude", 0, 0.99, &a->drift_amplitude));
    GEOMOCAP_RETURN_IF_ERROR(dr.Number("period_frames", 1, 1e7, &a->drift_period_frames));
    GEOMOCAP_RETURN_IF_ERROR(dr.Number("rate_per_s", -1, 1, &a->drift_rate_per_s));
    GEOMOCAP_RETURN_IF_ERROR(Choice(dr, "shape", synth::ParseDriftShape, "ramp or triangle", &a->drift_shape));
    GEOMOCAP_RETURN_IF_ERROR(dr.Number("gain_min", 0.05, 1, &a->gain_min));
    GEOMOCAP_RETURN_IF_ERROR(dr.Number("gain_max", 1, 3, &a->gain_max));
    GEOMOCAP_RETURN_IF_ERROR(dr.Number("gradient", 0, 0.5, &a->gradient));
    GEOMOCAP_RETURN_IF_ERROR(dr.Number("gradient_turn_deg_per_s", -3600, 3600, &a->gradient_turn_deg_per_s));
    if (a->drift_shape == synth::DriftShape::kTriangle && a->gain_min == a->gain_max) {
      return DataError(dr.Where("gain_max") + ": a triangle drift needs gain_min < gain_max");
    }
  }
  if (r.Has("shadow")) {
    const json& d = j["shadow"];
    if (!d.is_object()) return DataError(r.Where("shadow") + ": expected an object");
    const Reader sr(d, r.Where("shadow"));
    GEOMOCAP_RETURN_IF_ERROR(sr.Unknown({"strength", "ratio", "softness_px", "behind", "reach_px", "depth_px", "light_side"}));
    synth::CastShadowOptions& c = a->shadow;
    GEOMOCAP_RETURN_IF_ERROR(sr.Number("strength", 0, 1, &c.shape.strength));
    GEOMOCAP_RETURN_IF_ERROR(sr.Number("ratio", 0.01, 0.99, &c.ratio));
    GEOMOCAP_RETURN_IF_ERROR(sr.Number("softness_px", 0, 100, &c.softness_px));
    GEOMOCAP_RETURN_IF_ERROR(sr.Number("behind", 0, 3, &c.behind));
    GEOMOCAP_RETURN_IF_ERROR(sr.Number("reach_px", 0, 4096, &c.shape.reach_px));
    GEOMOCAP_RETURN_IF_ERROR(sr.Number("depth_px", 0, 4096, &c.shape.depth_px));
    GEOMOCAP_RETURN_IF_ERROR(sr.Number("light_side", -1, 1, &c.shape.light_side));
  }
  return Status::Ok();
}

Status ParseOne(const json& j, const std::string& where, const fs::path& base, SequenceSpec* spec) {
  if (!j.is_object()) return DataError((where.empty() ? std::string("sequence") : where) + ": expected an object");
  const Reader r(j, where);
  GEOMOCAP_RETURN_IF_ERROR(r.Unknown({"name", "motion", "bvh", "map", "views", "size", "projection", "fps", "frames",
                                      "max_frames", "seed", "body", "camera", "noise", "rgb", "video", "profile", "comment",
                                      "start_frame", "visibility_margin", "appearance", "codec", "mjpg_quality"}));
  synth::SequenceOptions& o = spec->options;
  if (!r.Has("name")) return DataError(r.Where("name") + ": missing");
  GEOMOCAP_RETURN_IF_ERROR(r.String("name", &spec->name));
  if (!ValidName(spec->name)) return DataError(r.Where("name") + ": '" + spec->name + "' is not a valid folder name");
  o.camera.image_size = cv::Size(320, 240);
  GEOMOCAP_RETURN_IF_ERROR(r.String("profile", &spec->profile));
  if (spec->profile.empty()) spec->profile = "biped_standing";
  if (!ValidName(spec->profile)) return DataError(r.Where("profile") + ": '" + spec->profile + "' is not a profile name");

  std::string motion, bvh, map, views, projection;
  GEOMOCAP_RETURN_IF_ERROR(r.String("motion", &motion));
  GEOMOCAP_RETURN_IF_ERROR(r.String("bvh", &bvh));
  GEOMOCAP_RETURN_IF_ERROR(r.String("map", &map));
  if (motion.empty() == bvh.empty()) return DataError(r.Where("motion") + ": give exactly one of 'motion' and 'bvh'");
  if (!motion.empty()) o.motion = motion;
  if (!bvh.empty()) {
    if (map.empty()) return DataError(r.Where("map") + ": a 'bvh' sequence needs its bone map");
    o.bvh_path = Resolve(base, bvh);
    o.bone_map_path = Resolve(base, map);
  }
  GEOMOCAP_RETURN_IF_ERROR(r.String("views", &views));
  if (!views.empty() && !synth::ParseViewSet(views, &o.views)) {
    return DataError(r.Where("views") + ": '" + views + "' is not front, side or both");
  }
  if (r.Has("size")) {
    const json& s = j["size"];
    if (!s.is_array() || s.size() != 2 || !s[0].is_number_integer() || !s[1].is_number_integer() ||
        s[0].get<long>() < 16 || s[1].get<long>() < 16 || s[0].get<long>() > 8192 || s[1].get<long>() > 8192) {
      return DataError(r.Where("size") + ": expected [width, height], integers in [16, 8192]");
    }
    o.camera.image_size = cv::Size(s[0].get<int>(), s[1].get<int>());
  }
  GEOMOCAP_RETURN_IF_ERROR(r.String("projection", &projection));
  if (!projection.empty() && !synth::ParseProjection(projection, &o.camera.projection)) {
    return DataError(r.Where("projection") + ": '" + projection + "' is not pinhole or orthographic");
  }
  GEOMOCAP_RETURN_IF_ERROR(r.Number("fps", 1, 1000, &o.frame_rate_hz));
  long frames = o.num_frames, max_frames = o.max_frames, seed = 0;
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("frames", 0, 1000000, &frames));
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("max_frames", 0, 1000000, &max_frames));
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("seed", 0, 1L << 62, &seed));
  o.num_frames = static_cast<int>(frames);
  o.max_frames = static_cast<int>(max_frames);
  o.seed = static_cast<uint64_t>(seed);
  long start = 0;
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("start_frame", 0, 1000000, &start));
  o.start_frame = static_cast<int>(start);
  GEOMOCAP_RETURN_IF_ERROR(r.Number("visibility_margin", 0, 0.5, &o.visibility_margin));
  if (r.Has("body")) {
    const json& b = j["body"];
    if (!b.is_object()) return DataError(r.Where("body") + ": expected an object");
    const Reader br(b, r.Where("body"));
    GEOMOCAP_RETURN_IF_ERROR(br.Unknown({"shape", "clothing", "height_m"}));
    std::string shape, clothing;
    GEOMOCAP_RETURN_IF_ERROR(br.String("shape", &shape));
    GEOMOCAP_RETURN_IF_ERROR(br.String("clothing", &clothing));
    if (!shape.empty() && !synth::ParseBodyShape(shape, &o.body.shape)) {
      return DataError(br.Where("shape") + ": '" + shape + "' is not average, thin, broad or child");
    }
    if (!clothing.empty() && !synth::ParseClothing(clothing, &o.body.clothing)) {
      return DataError(br.Where("clothing") + ": unknown clothing '" + clothing + "'");
    }
    GEOMOCAP_RETURN_IF_ERROR(br.Number("height_m", 0.5, 2.5, &o.body.height_m));
  }
  if (r.Has("camera")) {
    const json& c = j["camera"];
    if (!c.is_object()) return DataError(r.Where("camera") + ": expected an object");
    const Reader cr(c, r.Where("camera"));
    GEOMOCAP_RETURN_IF_ERROR(cr.Unknown({"fill", "distance_start", "distance_end", "fov_y_deg", "pitch_deg", "yaw_deg"}));
    GEOMOCAP_RETURN_IF_ERROR(cr.Number("fill", 0.05, 1, &o.camera.fill));
    GEOMOCAP_RETURN_IF_ERROR(cr.Number("fov_y_deg", 1, 170, &o.camera.fov_y_deg));
    GEOMOCAP_RETURN_IF_ERROR(cr.Number("pitch_deg", -80, 80, &o.pitch_deg));
    GEOMOCAP_RETURN_IF_ERROR(cr.Number("yaw_deg", -180, 180, &o.yaw_deg));
    if (cr.Has("distance_start") || cr.Has("distance_end")) {
      o.motion_camera_schedule = false;
      GEOMOCAP_RETURN_IF_ERROR(cr.Number("distance_start", 0.05, 20, &o.camera.distance_factor_start));
      GEOMOCAP_RETURN_IF_ERROR(cr.Number("distance_end", 0.05, 20, &o.camera.distance_factor_end));
    }
  }
  if (r.Has("noise")) GEOMOCAP_RETURN_IF_ERROR(ParseNoise(j["noise"], r.Where("noise"), &o.noise));
  GEOMOCAP_RETURN_IF_ERROR(r.Bool("rgb", &o.rgb));
  GEOMOCAP_RETURN_IF_ERROR(r.Bool("video", &o.video));
  if (r.Has("appearance")) {
    if (!o.rgb) return DataError(r.Where("appearance") + ": the colour frames' look needs \"rgb\": true");
    GEOMOCAP_RETURN_IF_ERROR(ParseAppearance(j["appearance"], r.Where("appearance"), &o.appearance));
  }
  GEOMOCAP_RETURN_IF_ERROR(Choice(r, "codec", synth::ParseVideoFormat, "ffv1, mjpg or h264", &o.codec));
  if (r.Has("codec") && !o.video) return DataError(r.Where("codec") + ": needs \"video\": true");
  long quality = o.mjpg_quality;
  GEOMOCAP_RETURN_IF_ERROR(r.Integer("mjpg_quality", 0, 100, &quality));
  if (r.Has("mjpg_quality") && o.codec != synth::VideoFormat::kMjpg) {
    return DataError(r.Where("mjpg_quality") + ": only for \"codec\": \"mjpg\"");
  }
  o.mjpg_quality = static_cast<int>(quality);
  const Status valid = o.Validate();
  if (!valid.ok()) return DataError((where.empty() ? spec->name : where) + ": " + valid.message());
  return Status::Ok();
}

// CSV rows become the JSON objects ParseOne reads, so both formats share every check.
StatusOr<json> CsvToJson(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> header;
  json rows = json::array();
  int line_no = 0;
  static const std::set<std::string> kNumbers = {"width", "height", "fps", "frames", "max_frames", "seed",
                                                 "height_m", "shadow", "blocks", "speckle", "fragment",
                                                 "start_frame", "visibility_margin", "mjpg_quality"};
  static const std::set<std::string> kIntegers = {"width", "height", "frames", "max_frames", "seed", "start_frame", "mjpg_quality"};
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (header.empty()) {
      header = fields;
      continue;
    }
    if (fields.size() != header.size()) {
      return DataError(where + "expected " + std::to_string(header.size()) + " fields, found " +
                       std::to_string(fields.size()));
    }
    json row = json::object();
    json body = json::object(), noise = json::object();
    for (size_t k = 0; k < header.size(); ++k) {
      const std::string& key = header[k];
      const std::string& value = fields[k];
      if (value.empty()) continue;
      json v = value;
      if (kNumbers.count(key)) {
        try {
          size_t used = 0;
          if (kIntegers.count(key)) {
            v = std::stol(value, &used);
          } else {
            v = std::stod(value, &used);
          }
          if (used != value.size()) throw std::invalid_argument(value);
        } catch (const std::exception&) {
          return DataError(where + "field '" + key + "': '" + value + "' is not a number");
        }
      } else if (key.find('.') != std::string::npos) {
        // "appearance.drift.rate_per_s": a number when it reads as one, else the text.
        try {
          size_t used = 0;
          const double d = std::stod(value, &used);
          if (used == value.size()) v = value.find_first_of(".eE") == std::string::npos ? json(std::stol(value)) : json(d);
        } catch (const std::exception&) {
          // Not a number: the text.
        }
      } else if (key == "rgb" || key == "video") {
        if (value != "true" && value != "false") return DataError(where + "field '" + key + "': expected true or false");
        v = value == "true";
      }
      if (key == "width" || key == "height") {
        if (!row.contains("size")) row["size"] = json::array({320, 240});
        row["size"][key == "width" ? 0 : 1] = v;
      } else if (key == "shape" || key == "clothing" || key == "height_m") {
        body[key] = v;
      } else if (key == "shadow" || key == "blocks" || key == "speckle" || key == "fragment") {
        noise[key] = v;
      } else if (key.find('.') != std::string::npos) {
        // A dotted header names a nested key: "appearance.shadow.strength".
        json* at = &row;
        size_t start = 0;
        for (size_t dot = key.find('.'); dot != std::string::npos; start = dot + 1, dot = key.find('.', start)) {
          const std::string part = key.substr(start, dot - start);
          if (at->contains(part) && !(*at)[part].is_object()) {
            return DataError(where + "field '" + key + "': '" + part + "' is also a plain field");
          }
          at = &(*at)[part];
        }
        (*at)[key.substr(start)] = v;
      } else {
        row[key] = v;
      }
    }
    if (!body.empty()) row["body"] = body;
    if (!noise.empty()) row["noise"] = noise;
    row["__line"] = line_no;
    rows.push_back(row);
  }
  if (header.empty()) return DataError(name + ": empty manifest");
  return rows;
}

}  // namespace

StatusOr<std::vector<SequenceSpec>> ParseSequenceManifest(const std::string& text, const std::string& name,
                                                          const fs::path& base_dir) {
  std::vector<SequenceSpec> specs;
  const bool csv = fs::path(name).extension() == ".csv";
  json doc;
  if (csv) {
    GEOMOCAP_ASSIGN_OR_RETURN(doc, CsvToJson(text, name));
  } else {
    doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (doc.is_discarded()) return DataError(name + ": not valid JSON");
  }
  if (doc.is_object() && doc.contains("sequences")) doc = doc["sequences"];
  const bool many = doc.is_array();
  const json list = many ? doc : json::array({doc});
  for (size_t i = 0; i < list.size(); ++i) {
    json entry = list[i];
    std::string where = many ? "sequences[" + std::to_string(i) + "]" : "";
    if (csv && entry.is_object() && entry.contains("__line")) {
      where = "line " + std::to_string(entry["__line"].get<int>());
      entry.erase("__line");
    }
    SequenceSpec spec;
    spec.manifest = name;
    const Status s = ParseOne(entry, where, base_dir, &spec);
    if (!s.ok()) return DataError(name + ": " + s.message());
    specs.push_back(std::move(spec));
  }
  return specs;
}

StatusOr<std::vector<SequenceSpec>> LoadSequenceSpecs(const std::vector<std::string>& paths) {
  std::vector<SequenceSpec> all;
  std::map<std::string, fs::path> seen;
  for (const std::string& p : paths) {
    std::vector<fs::path> files;
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      for (const auto& e : fs::directory_iterator(p, ec)) {
        const auto ext = e.path().extension();
        if (e.is_regular_file() && (ext == ".json" || ext == ".csv")) files.push_back(e.path());
      }
      if (files.empty()) return NotFoundError("manifest folder '" + p + "' holds no .json or .csv file");
    } else if (p.find_first_of("*?[") != std::string::npos) {
      const fs::path dir = fs::path(p).has_parent_path() ? fs::path(p).parent_path() : fs::path(".");
      const std::string pattern = fs::path(p).filename().string();
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        if (e.is_regular_file() && ::fnmatch(pattern.c_str(), e.path().filename().c_str(), 0) == 0) {
          files.push_back(e.path());
        }
      }
      if (files.empty()) return NotFoundError("pattern '" + p + "' matches no manifest");
    } else {
      files.push_back(p);
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      std::ifstream in(f, std::ios::binary);
      if (!in) return NotFoundError("cannot open manifest '" + f.string() + "'");
      std::ostringstream text;
      text << in.rdbuf();
      GEOMOCAP_ASSIGN_OR_RETURN(std::vector<SequenceSpec> specs,
                                ParseSequenceManifest(text.str(), f.string(), f.parent_path()));
      for (SequenceSpec& s : specs) {
        const auto [it, inserted] = seen.emplace(s.name, f);
        if (!inserted) {
          return DataError(f.string() + ": sequence name '" + s.name + "' is already used in '" + it->second.string() + "'");
        }
        all.push_back(std::move(s));
      }
    }
  }
  return all;
}

}  // namespace geomocap::pipeline
