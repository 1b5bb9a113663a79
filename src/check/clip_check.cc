#include "geomocap/check/clip_check.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>

#include "geomocap/exporters/gltf_keys.h"
#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/pipeline/retarget_files.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/core/percentile.h"
#include "check_util.h"

namespace geomocap::check {
namespace {

using R = rig::BoneRole;

StatusOr<std::string> ReadBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return NotFoundError(path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) return DataError(path.string() + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path.string() + ": cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return IoError(path.string() + ": read failed");
  return s.str();
}

// ---- BVH: non-finite values found before the strict reader sees them ----

struct NonFinite {
  int frame = 0, line = 0;
  size_t column = 0;
  std::string token;
};

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// "nan", "-inf", "1.#INF", "1e999": what exporters write for values that are not numbers.
bool IsNonFiniteToken(std::string_view t) {
  std::string lower(t);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos || lower.find('#') != std::string::npos) return true;
  std::string_view s = t;
  if (s.size() > 1 && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec == std::errc::result_out_of_range && res.ptr == s.data() + s.size()) {
    const size_t e = s.find_first_of("eE");
    return !(e != std::string_view::npos && e + 1 < s.size() && s[e + 1] == '-');  // underflow is 0, not Inf
  }
  return false;
}

// The text with every non-finite motion value replaced by the same column's value in the
// previous frame (0 in the first), so the reader takes the file and a NaN makes no flip.
std::string HoldNonFinite(std::string_view text, std::vector<NonFinite>* found) {
  std::string out;
  size_t pos = 0;
  int line_no = 0;
  enum { kHierarchy, kMotion, kFrames } state = kHierarchy;
  int frame = 0;
  std::vector<std::string> previous;
  bool changed = false;
  while (pos <= text.size()) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, end - pos);
    ++line_no;
    std::string_view trimmed = line;
    while (!trimmed.empty() && IsBlank(trimmed.front())) trimmed.remove_prefix(1);
    std::string rebuilt;
    bool line_changed = false;
    if (state == kHierarchy && trimmed.starts_with("MOTION")) {
      state = kMotion;
    } else if (state == kMotion && trimmed.starts_with("Frame Time:")) {
      state = kFrames;
    } else if (state == kFrames && !trimmed.empty() && !std::all_of(trimmed.begin(), trimmed.end(), IsBlank)) {
      std::vector<std::string> tokens;
      size_t p = 0;
      while (true) {
        while (p < line.size() && IsBlank(line[p])) ++p;
        if (p >= line.size()) break;
        const size_t start = p;
        while (p < line.size() && !IsBlank(line[p])) ++p;
        tokens.emplace_back(line.substr(start, p - start));
      }
      for (size_t k = 0; k < tokens.size(); ++k) {
        if (!IsNonFiniteToken(tokens[k])) continue;
        found->push_back({frame, line_no, k, tokens[k]});
        tokens[k] = k < previous.size() ? previous[k] : "0";
        line_changed = true;
      }
      if (line_changed) {
        for (size_t k = 0; k < tokens.size(); ++k) rebuilt += (k ? " " : "") + tokens[k];
      }
      previous = std::move(tokens);
      ++frame;
    }
    if (line_changed) {
      if (!changed) out.assign(text.substr(0, pos));
      changed = true;
      out += rebuilt;
    } else if (changed) {
      out += line;
    }
    if (end >= text.size()) break;
    if (changed) out += '\n';
    pos = end + 1;
  }
  return changed ? out : std::string(text);
}

// ---- glTF raw keys ----

// NaN/Inf, key times and quaternion norms of every animation, from the stored values.
void CheckGltfAnimations(const exporters::GltfFileKeys& file, const ClipCheckOptions& options, ClipCheckReport* r) {
  int listed_nan = 0, listed_norm = 0;
  for (size_t ai = 0; ai < file.animations.size(); ++ai) {
    const exporters::GltfAnimationKeys& anim = file.animations[ai];
    const bool chosen = static_cast<int>(ai) == options.animation;
    if (chosen) r->channels = static_cast<int>(anim.channels.size());
    for (const exporters::GltfChannelKeys& ch : anim.channels) {
      const std::string& where = ch.where;
      if (ch.sampler < 0 || ch.sampler >= anim.samplers) {
        AddIssue(r, IssueSeverity::kError, "structure", where + ": no sampler " + std::to_string(ch.sampler));
        continue;
      }
      const int width = ch.width;
      const std::vector<float>* times = &ch.times;
      const std::vector<float>* values = &ch.values;
      if (!ch.keys_status.ok()) {
        const Status& bad = ch.keys_status;
        AddIssue(r, bad.code() == StatusCode::kUnsupported ? IssueSeverity::kWarning : IssueSeverity::kError, "structure", bad.message());
        continue;
      }
      const bool cubic = ch.interpolation == "CUBICSPLINE";
      const size_t keys = times->size();
      const size_t per_key = (cubic ? 3 : 1) * static_cast<size_t>(width);
      if (chosen) r->keys += static_cast<int>(keys);
      if (ch.target_path != "weights" && values->size() != keys * per_key) {
        AddIssue(r, IssueSeverity::kError, "structure",
                 where + ": " + std::to_string(keys) + " key times but " + std::to_string(values->size() / static_cast<size_t>(width)) + " values");
        continue;
      }
      for (size_t k = 0; k < keys; ++k) {
        const float t = (*times)[k];
        if (!std::isfinite(t)) {
          ++r->non_finite;
          if (listed_nan++ < options.max_listed) AddIssue(r, IssueSeverity::kError, "non_finite", where + " key " + std::to_string(k) + ": time is " + std::to_string(t), static_cast<int>(k));
        } else if (k > 0 && !(t > (*times)[k - 1])) {
          AddIssue(r, IssueSeverity::kError, "key_times",
                   where + " key " + std::to_string(k) + ": time " + Fixed(t, 4) + " s not after the previous key's " + Fixed((*times)[k - 1], 4) + " s",
                   static_cast<int>(k));
          break;
        }
      }
      if (ch.target_path == "weights") continue;
      for (size_t k = 0; k < keys; ++k) {
        // A cubic spline key is in-tangent, value, out-tangent: only the value is a rotation.
        const float* v = values->data() + k * per_key + (cubic ? static_cast<size_t>(width) : 0);
        const std::string key = where + " key " + std::to_string(k) + " (t=" + Fixed((*times)[k], 3) + " s)";
        bool finite = true;
        for (size_t c = 0; c < per_key; ++c) finite = finite && std::isfinite(values->data()[k * per_key + c]);
        if (!finite) {
          ++r->non_finite;
          if (listed_nan++ < options.max_listed) AddIssue(r, IssueSeverity::kError, "non_finite", key + ": NaN or Inf", static_cast<int>(k));
          continue;
        }
        if (width != 4) continue;
        double squared = 0;
        for (int c = 0; c < 4; ++c) squared += static_cast<double>(v[c]) * static_cast<double>(v[c]);
        const double norm = std::sqrt(squared);
        ++r->rotation_keys;
        r->min_quaternion_norm = std::min(r->min_quaternion_norm, norm);
        r->max_quaternion_norm = std::max(r->max_quaternion_norm, norm);
        const double off = std::abs(norm - 1);
        if (off > options.quaternion_warn) {
          ++r->off_unit_quaternions;
          const bool error = off > options.quaternion_error;
          if (error || listed_norm < options.max_listed) {
            AddIssue(r, error ? IssueSeverity::kError : IssueSeverity::kWarning, "quaternion_norm",
                     key + ": quaternion norm " + Fixed(norm, 6) + (error ? " (not a rotation)" : " (not unit)"), static_cast<int>(k));
            if (!error) ++listed_norm;
          }
        }
      }
    }
  }
}

// ---- checks on the sampled clip ----

void CheckFlips(const rig::Clip& clip, const ClipCheckOptions& options, ClipCheckReport* r) {
  const double limit = options.flip_deg * std::numbers::pi / 180;
  int listed = 0;
  for (int f = 1; f < clip.num_frames(); ++f) {
    const rig::Pose& a = clip.poses[static_cast<size_t>(f - 1)];
    const rig::Pose& b = clip.poses[static_cast<size_t>(f)];
    bool any = false;
    for (size_t j = 0; j < b.local_rotations.size() && j < a.local_rotations.size(); ++j) {
      const double angle = a.local_rotations[j].angularDistance(b.local_rotations[j]);  // sign-agnostic
      if (!(angle > limit)) continue;
      ++r->flips;
      any = true;
      if (listed++ < options.max_listed) {
        AddIssue(r, IssueSeverity::kWarning, "flip",
                 "frame " + std::to_string(f) + ": joint '" + clip.skeleton.joints[j].name + "' turns " + Fixed(angle * 180 / std::numbers::pi, 1) +
                     " deg from frame " + std::to_string(f - 1),
                 f);
      }
    }
    r->frames_with_flips += any ? 1 : 0;
  }
  if (listed > options.max_listed) {
    AddIssue(r, IssueSeverity::kWarning, "flip", std::to_string(r->flips - options.max_listed) + " more flip(s) not listed");
  }
}

// The common units, when the standing height is a human's (1 to 2.5 m) in one of them.
void GuessUnit(double height, ClipCheckReport::Feet* feet) {
  struct Unit { double per_metre; const char* name; };
  for (const Unit u : {Unit{1, "metres"}, Unit{39.37, "inches"}, Unit{100, "centimetres"}, Unit{1000, "millimetres"}}) {
    if (height / u.per_metre >= 1 && height / u.per_metre <= 2.5) {
      feet->units_per_metre = u.per_metre;
      feet->unit = u.name;
      return;
    }
  }
  feet->units_per_metre = height / 1.75;
  feet->unit = "file units scaled to a 1.75 m subject";
}

void CheckFeet(const rig::Clip& clip, const retarget::Character& c, bool is_gltf, const ClipCheckOptions& options, ClipCheckReport* r) {
  ClipCheckReport::Feet& feet = r->feet;
  feet.checked = true;
  feet.left = c.skeleton.joints[static_cast<size_t>(c.roles[static_cast<size_t>(R::kLeftAnkle)].joint)].name;
  feet.right = c.skeleton.joints[static_cast<size_t>(c.roles[static_cast<size_t>(R::kRightAnkle)].joint)].name;
  feet.up = retarget::CanonicalAxes(c).row(1).transpose();
  if (options.units_per_metre > 0) {
    feet.units_per_metre = options.units_per_metre;
    feet.unit = Fixed(options.units_per_metre, 4) + " units per metre (given)";
  } else if (is_gltf) {
    feet.units_per_metre = 1;
    feet.unit = "metres";
  } else {
    GuessUnit(retarget::StandingHeight(c), &feet);
  }
  const Eigen::Vector3d up = feet.up;
  const double scale = 1 / feet.units_per_metre;
  const size_t n = static_cast<size_t>(clip.num_frames());
  // Per foot, per frame: its ankle and toe (metres), and which of them is lower.
  struct FootFrame { std::array<Eigen::Vector3d, 2> p; double height = 0; int low = 0; bool valid = false; };
  std::array<std::vector<FootFrame>, 2> track{std::vector<FootFrame>(n), std::vector<FootFrame>(n)};
  std::vector<Eigen::Isometry3d> world(c.skeleton.joints.size());
  std::vector<double> lowest;
  for (size_t f = 0; f < n; ++f) {
    if (!rig::ComputeWorldTransforms(c.skeleton, clip.poses[f], world)) continue;
    double low = std::numeric_limits<double>::infinity();
    bool finite = true;
    for (int side = 0; side < 2; ++side) {
      FootFrame& ff = track[static_cast<size_t>(side)][f];
      ff.p[0] = scale * retarget::RolePosition(c, world, side == 0 ? R::kLeftAnkle : R::kRightAnkle);
      ff.p[1] = scale * retarget::RolePosition(c, world, side == 0 ? R::kLeftToe : R::kRightToe);
      ff.low = up.dot(ff.p[1]) < up.dot(ff.p[0]) ? 1 : 0;
      ff.height = up.dot(ff.p[static_cast<size_t>(ff.low)]);
      ff.valid = ff.p[0].allFinite() && ff.p[1].allFinite();
      finite = finite && ff.valid;
      low = std::min(low, ff.height);
    }
    if (finite) lowest.push_back(low);
    else track[0][f].valid = track[1][f].valid = false;
  }
  if (lowest.empty()) {
    feet.checked = false;
    feet.why_not = "no frame with finite foot positions";
    return;
  }
  feet.lowest_m = *std::min_element(lowest.begin(), lowest.end());
  feet.ground_m = Percentile(lowest, 0.1);
  const double per_frame = options.skate_rate_hz > 0 ? options.skate_distance_m * options.skate_rate_hz * clip.frame_time_s : options.skate_distance_m;
  auto horizontal = [&up](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d d = a - b;
    return (d - up.dot(d) * up).norm();
  };
  std::vector<char> any_contact(n, 0);
  std::vector<double> slides;
  int skating = 0, first_skate = -1;
  for (size_t side = 0; side < 2; ++side) {
    const std::vector<FootFrame>& t = track[side];
    size_t begin = 0;
    bool in = false;
    for (size_t f = 0; f <= n; ++f) {
      const bool contact = f < n && t[f].valid && t[f].height - feet.ground_m < options.contact_height_m;
      if (contact) {
        ++feet.contact_frames;
        any_contact[f] = 1;
        if (in) {
          // The point that is down now, where it was a frame ago.
          const size_t p = static_cast<size_t>(t[f].low);
          if (horizontal(t[f].p[p], t[f - 1].p[p]) > per_frame) {
            ++skating;
            if (first_skate < 0 || static_cast<int>(f) < first_skate) first_skate = static_cast<int>(f);
          }
        } else {
          begin = f;
        }
      } else if (in) {
        const size_t p = static_cast<size_t>(t[begin].low);
        slides.push_back(horizontal(t[f - 1].p[p], t[begin].p[p]));
      }
      in = contact;
    }
  }
  feet.contacts = static_cast<int>(slides.size());
  feet.contact_share = static_cast<double>(std::count(any_contact.begin(), any_contact.end(), 1)) / static_cast<double>(lowest.size());
  feet.skating_share = feet.contact_frames > 0 ? static_cast<double>(skating) / feet.contact_frames : 0;
  if (!slides.empty()) {
    double sum = 0;
    for (double s : slides) sum += s;
    feet.mean_slide_m = sum / static_cast<double>(slides.size());
    feet.max_slide_m = *std::max_element(slides.begin(), slides.end());
  }
  if (std::abs(feet.ground_m) > options.contact_height_m) {
    AddIssue(r, IssueSeverity::kWarning, "ground_offset",
             "the feet rest " + Fixed(100 * std::abs(feet.ground_m), 1) + " cm " + (feet.ground_m > 0 ? "above" : "below") +
                 " the plane through the origin: importers will show the subject " + (feet.ground_m > 0 ? "floating" : "sunk into the floor"));
  }
  if (skating > 0 && feet.skating_share > options.max_skating_share) {
    AddIssue(r, IssueSeverity::kWarning, "skating",
             "the feet skate in " + Fixed(100 * feet.skating_share, 1) + " % of contact frames (first at frame " + std::to_string(first_skate) +
                 "), mean slide " + Fixed(100 * feet.mean_slide_m, 1) + " cm per contact",
             first_skate);
  }
}

// The Character the feet are found through: the map file, a VRM's humanoid, or AutoBoneMap.
StatusOr<retarget::Character> FootCharacter(const std::filesystem::path& path, const rig::Skeleton& skeleton, const rig::Pose& rest, bool vrm,
                                            const ClipCheckOptions& options, std::string* map_name) {
  const bool automatic = options.map.empty() || options.map == "auto";
  if (automatic && vrm) {
    GEOMOCAP_ASSIGN_OR_RETURN(pipeline::CharacterFile f, pipeline::LoadCharacterFile(path, "auto", options.animation));
    *map_name = "vrm humanoid";
    return std::move(f.character);
  }
  rig::BoneMap map;
  if (automatic) {
    GEOMOCAP_ASSIGN_OR_RETURN(map, retarget::AutoBoneMap(skeleton));
    *map_name = "auto";
  } else {
    auto loaded = rig::LoadBoneMapJson(options.map);
    if (!loaded.ok()) return InvalidArgumentError("--map: " + loaded.status().message());
    map = std::move(*loaded);
    *map_name = options.map;
  }
  return retarget::MakeCharacter(skeleton, rest, map);
}

void StructureFromSkeleton(const rig::Skeleton& s, ClipCheckReport* r) {
  std::vector<int> depth(s.joints.size(), 1);
  for (size_t j = 0; j < s.joints.size(); ++j) {
    r->joint_names.push_back(s.joints[j].name);
    r->parents.push_back(s.joints[j].parent);
    if (s.joints[j].parent >= 0) depth[j] = depth[static_cast<size_t>(s.joints[j].parent)] + 1;
    r->depth = std::max(r->depth, depth[j]);
    r->end_sites += s.joints[j].end_site ? 1 : 0;
  }
}

// Flips and feet, shared by both formats.
// Finite values no capture or animation holds: a joint more than a thousand kilometres from the
// origin (the writers would turn 1e308 into +-Infinity in a float or a unit conversion).
// `max_units`: that distance in the file's units.
constexpr double kMaxPlausibleMetres = 1e6;

void CheckPlausible(const rig::Clip& clip, double max_units, const std::string& unit, const ClipCheckOptions& options, ClipCheckReport* r) {
  int listed = 0, found = 0;
  for (size_t f = 0; f < clip.poses.size(); ++f) {
    const rig::Pose& p = clip.poses[f];
    for (size_t j = 0; j < clip.skeleton.joints.size(); ++j) {
      const Eigen::Vector3d v = j == 0 ? p.root_translation : (p.local_translations.empty() ? Eigen::Vector3d::Zero() : p.local_translations[j]);
      if (!(v.cwiseAbs().maxCoeff() > max_units)) continue;
      ++found;
      if (listed++ >= options.max_listed) continue;
      char value[64];
      std::snprintf(value, sizeof value, "%.3g", v.cwiseAbs().maxCoeff());
      AddIssue(r, IssueSeverity::kError, "implausible",
               "frame " + std::to_string(f) + ": joint '" + clip.skeleton.joints[j].name + "' position " + value + " " + unit +
                   " is beyond the plausible 1e6 m",
               static_cast<int>(f));
    }
  }
  if (found > options.max_listed) {
    AddIssue(r, IssueSeverity::kError, "implausible", std::to_string(found - options.max_listed) + " more implausible position(s) not listed");
  }
}

void CheckMotion(const std::filesystem::path& path, const rig::Clip& clip, const rig::Pose& rest, bool is_gltf, bool vrm,
                 const ClipCheckOptions& options, ClipCheckReport* r, Status* fatal) {
  CheckFlips(clip, options, r);
  if (clip.num_frames() == 0) return;
  std::string map_name;
  auto character = FootCharacter(path, clip.skeleton, rest, vrm, options, &map_name);
  if (!character.ok()) {
    if (character.status().code() == StatusCode::kInvalidArgument && !(options.map.empty() || options.map == "auto")) {
      *fatal = character.status();
      return;
    }
    r->feet.why_not = character.status().message();
    AddIssue(r, IssueSeverity::kWarning, "no_feet", "feet not checked: " + character.status().message());
    return;
  }
  r->feet.map = map_name;
  CheckFeet(clip, *character, is_gltf, options, r);
}

StatusOr<ClipCheckReport> CheckBvh(const std::filesystem::path& path, const std::string& text, const ClipCheckOptions& options) {
  ClipCheckReport r;
  r.file = path;
  r.format = "bvh";
  std::vector<NonFinite> bad;
  const std::string held = HoldNonFinite(text, &bad);
  GEOMOCAP_ASSIGN_OR_RETURN(rig::BvhClip bvh, rig::ParseBvh(held, path.string()));
  StructureFromSkeleton(bvh.clip.skeleton, &r);
  // Columns of a frame line -> (joint, channel).
  std::vector<std::pair<size_t, rig::BvhChannel>> columns;
  for (size_t j = 0; j < bvh.channels.size(); ++j) {
    for (rig::BvhChannel ch : bvh.channels[j]) columns.emplace_back(j, ch);
  }
  r.channels = static_cast<int>(columns.size());
  r.frames = bvh.clip.num_frames();
  r.frame_time_s = bvh.clip.frame_time_s;
  r.notes = bvh.warnings;
  for (const NonFinite& nf : bad) {
    if (nf.frame >= r.frames) continue;  // beyond the declared frames: ignored, as the reader does
    ++r.non_finite;
    if (r.non_finite > options.max_listed) continue;
    const std::string what = nf.column < columns.size() ? "joint '" + bvh.clip.skeleton.joints[columns[nf.column].first].name + "' " +
                                                             rig::BvhChannelName(columns[nf.column].second)
                                                       : "column " + std::to_string(nf.column + 1);
    AddIssue(&r, IssueSeverity::kError, "non_finite",
             path.filename().string() + ":" + std::to_string(nf.line) + ": frame " + std::to_string(nf.frame) + ": " + what + " is '" + nf.token + "'", nf.frame);
  }
  if (r.non_finite > options.max_listed) {
    AddIssue(&r, IssueSeverity::kError, "non_finite", std::to_string(r.non_finite - options.max_listed) + " more non-finite value(s) not listed");
  }
  if (r.frames == 0) AddIssue(&r, IssueSeverity::kWarning, "no_frames", "the file declares no frames: a skeleton, no motion");
  // The unit when given, else the smallest any BVH uses (millimetres): no false alarm.
  CheckPlausible(bvh.clip, kMaxPlausibleMetres * (options.units_per_metre > 0 ? options.units_per_metre : 1000), "units", options, &r);
  Status fatal;
  CheckMotion(path, bvh.clip, rig::RestPose(bvh.clip.skeleton), false, false, options, &r, &fatal);
  GEOMOCAP_RETURN_IF_ERROR(fatal);
  return r;
}

StatusOr<ClipCheckReport> CheckGltf(const std::filesystem::path& path, const std::string& bytes, bool binary, const ClipCheckOptions& options) {
  const std::string file = path.string();
  ClipCheckReport r;
  r.file = path;
  r.format = binary ? "glb" : "gltf";
  GEOMOCAP_ASSIGN_OR_RETURN(const exporters::GltfFileKeys stored, exporters::ReadGltfKeys(bytes, file, path.parent_path()));
  if (!stored.warnings.empty()) r.notes.push_back("tinygltf: " + stored.warnings);
  r.nodes = static_cast<int>(stored.node_names.size());
  r.skins = stored.skins;
  r.meshes = stored.meshes;
  r.animations = static_cast<int>(stored.animations.size());
  for (const exporters::GltfAnimationKeys& a : stored.animations) r.animation_names.push_back(a.name);
  if (stored.skins == 0 && stored.animations.empty()) return DataError(file + ": not a clip: no skin and no animation");
  if (!stored.animations.empty() && options.animation >= r.animations) {
    return InvalidArgumentError(file + ": no animation " + std::to_string(options.animation) + " (the file has " + std::to_string(r.animations) + ")");
  }
  if (stored.animations.empty()) AddIssue(&r, IssueSeverity::kWarning, "no_frames", "no animation: a skeleton, no motion");
  CheckGltfAnimations(stored, options, &r);
  RunValidator(path, options, &r);

  auto g = exporters::ReadGltfClip(path, {.animation = options.animation});
  if (!g.ok()) {
    AddIssue(&r, IssueSeverity::kError, "reader", "the skeleton or animation cannot be sampled: " + g.status().message());
    return r;
  }
  for (const std::string& w : g->warnings) r.notes.push_back(w);
  StructureFromSkeleton(g->clip.skeleton, &r);
  r.frames = stored.animations.empty() ? 0 : g->clip.num_frames();
  r.frame_time_s = g->clip.frame_time_s;
  CheckPlausible(g->clip, kMaxPlausibleMetres, "m", options, &r);  // glTF is in metres
  Status fatal;
  if (r.frames > 0) CheckMotion(path, g->clip, g->rest, true, !g->humanoid.empty(), options, &r, &fatal);
  GEOMOCAP_RETURN_IF_ERROR(fatal);
  return r;
}

}  // namespace

bool ClipCheckOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(flip_deg > 0 && flip_deg <= 180)) return fail("flip_deg must be in (0, 180]");
  if (!(contact_height_m > 0) || !(skate_distance_m > 0)) return fail("contact_height_m and skate_distance_m must be positive");
  if (!(skate_rate_hz >= 0)) return fail("skate_rate_hz must be >= 0");
  if (!(units_per_metre >= 0)) return fail("units_per_metre must be >= 0 (0: guessed)");
  if (!(quaternion_warn > 0) || !(quaternion_error >= quaternion_warn)) return fail("need 0 < quaternion_warn <= quaternion_error");
  if (!(max_skating_share >= 0 && max_skating_share <= 1)) return fail("max_skating_share must be in [0, 1]");
  if (animation < 0 || max_listed < 0) return fail("animation and max_listed must be >= 0");
  return true;
}

int ClipCheckReport::num_errors() const {
  return static_cast<int>(std::count_if(issues.begin(), issues.end(), [](const CheckIssue& i) { return i.severity == IssueSeverity::kError; }));
}
int ClipCheckReport::num_warnings() const { return static_cast<int>(issues.size()) - num_errors(); }
bool ClipCheckReport::Passed(bool strict) const { return num_errors() == 0 && (!strict || num_warnings() == 0); }

StatusOr<ClipCheckReport> CheckClipFile(const std::filesystem::path& path, const ClipCheckOptions& options) {
  if (std::string why; !options.IsValid(&why)) return InvalidArgumentError("check options: " + why);
  GEOMOCAP_ASSIGN_OR_RETURN(const std::string bytes, ReadBytes(path));
  std::string_view head(bytes);
  if (head.starts_with("\xEF\xBB\xBF")) head.remove_prefix(3);
  if (head.starts_with("glTF")) return CheckGltf(path, bytes, true, options);
  const size_t first = head.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && head.substr(first).starts_with("HIERARCHY")) return CheckBvh(path, bytes, options);
  if (first != std::string_view::npos && head[first] == '{') return CheckGltf(path, bytes, false, options);
  if (bytes.empty()) return DataError(path.string() + ": empty file, not a clip");
  return DataError(path.string() + ": not a clip: neither a BVH (it does not begin with HIERARCHY) nor a glTF (no GLB magic 'glTF', no JSON)");
}

}  // namespace geomocap::check
