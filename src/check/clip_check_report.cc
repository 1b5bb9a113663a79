// The check's report for people (text) and machines (JSON).
#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "check_util.h"

namespace geomocap::check {
namespace {

const char* SeverityName(IssueSeverity s) { return s == IssueSeverity::kError ? "error" : "warning"; }

std::string Plural(int n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); }

}  // namespace

std::string FormatClipCheckText(const ClipCheckReport& r, bool strict) {
  std::string s;
  auto line = [&s](const std::string& l) { s += l + "\n"; };
  const bool gltf = r.format != "bvh";
  line(r.file.string() + ": " + (r.format == "bvh" ? "BVH" : r.format == "glb" ? "glTF binary (GLB)" : "glTF (JSON)"));
  if (gltf) {
    std::string names;
    for (size_t i = 0; i < r.animation_names.size() && i < 5; ++i) names += (i ? ", '" : "'") + r.animation_names[i] + "'";
    line("  structure: " + Plural(r.nodes, "node", "nodes") + ", " + Plural(r.skins, "skin", "skins") + ", " + Plural(r.meshes, "mesh", "meshes") + ", " +
         Plural(r.animations, "animation", "animations") + (names.empty() ? "" : " (" + names + (r.animations > 5 ? ", ..." : "") + ")"));
  }
  if (!r.joint_names.empty()) {
    line("  skeleton: " + Plural(static_cast<int>(r.joint_names.size()), "joint", "joints") + ", root '" + r.joint_names[0] + "', depth " +
         std::to_string(r.depth) + ", " + Plural(r.end_sites, "end site", "end sites") +
         (gltf ? "" : ", " + std::to_string(r.channels) + " channels a frame"));
  }
  if (gltf && r.animations > 0) line("  animation: " + Plural(r.channels, "channel", "channels") + ", " + Plural(r.keys, "key", "keys"));
  if (r.frame_time_s > 0) {
    line("  frames: " + std::to_string(r.frames) + " at " + Fixed(1 / r.frame_time_s, 2) + " fps (frame time " + Fixed(r.frame_time_s, 6) + " s), " +
         Fixed(r.frames > 1 ? (r.frames - 1) * r.frame_time_s : 0, 2) + " s");
  }
  line(std::string("  values: ") + (r.non_finite == 0 ? "no NaN or Inf" : Plural(r.non_finite, "NaN/Inf", "NaN/Inf") + (gltf ? " keys" : " values")));
  if (gltf) {
    line("  quaternions: " + Plural(r.rotation_keys, "rotation key", "rotation keys") +
         (r.rotation_keys > 0 ? ", norms " + Fixed(r.min_quaternion_norm, 6) + " to " + Fixed(r.max_quaternion_norm, 6) + ", " +
                                    std::to_string(r.off_unit_quaternions) + " not unit"
                              : ""));
  }
  if (r.frames > 1) {
    std::string first;
    int shown = 0, last = -1;
    for (const CheckIssue& i : r.issues) {
      if (i.code != "flip" || i.frame < 0 || i.frame == last || shown == 5) continue;
      first += (shown++ ? ", " : "") + std::to_string(i.frame);
      last = i.frame;
    }
    line("  flips: " + (r.flips == 0 ? std::string("none") : Plural(r.flips, "joint-frame", "joint-frames") + " in " + Plural(r.frames_with_flips, "frame", "frames") +
                                                             ", first at frame(s) " + first));
  }
  const ClipCheckReport::Feet& f = r.feet;
  if (f.checked) {
    line("  feet (" + f.map + " map: '" + f.left + "', '" + f.right + "'; up " + AxisName(f.up) + "; " + f.unit + "): lowest " +
         Fixed(100 * f.lowest_m, 1) + " cm, ground " + Fixed(100 * f.ground_m, 1) + " cm above the origin plane");
    line("    contact in " + Fixed(100 * f.contact_share, 1) + " % of frames (" + Plural(f.contacts, "contact", "contacts") + "), skating in " +
         Fixed(100 * f.skating_share, 1) + " % of contact frames, slide " + Fixed(100 * f.mean_slide_m, 1) + " cm per contact (max " +
         Fixed(100 * f.max_slide_m, 1) + ")");
  } else if (!f.why_not.empty()) {
    line("  feet: not checked (" + f.why_not + ")");
  }
  using V = ClipCheckReport::Validator;
  if (r.validator.state == V::State::kNotInstalled) line("  Khronos validator: not installed (skipped)");
  if (r.validator.state == V::State::kFailed) line("  Khronos validator: could not run (" + r.validator.detail + ")");
  if (r.validator.state == V::State::kRan) {
    line("  Khronos validator: " + Plural(r.validator.errors, "error", "errors") + ", " + Plural(r.validator.warnings, "warning", "warnings") + ", " +
         Plural(r.validator.infos, "info", "infos") + ", " + Plural(r.validator.hints, "hint", "hints"));
  }
  for (const std::string& n : r.notes) line("  note: " + n);
  for (const CheckIssue& i : r.issues) line(std::string(SeverityName(i.severity)) + ": " + i.message);
  line(std::string(r.Passed(strict) ? "OK" : "FAILED") + ": " + Plural(r.num_errors(), "error", "errors") + ", " +
       Plural(r.num_warnings(), "warning", "warnings") + (strict ? " (strict: warnings fail)" : ""));
  return s;
}

std::string FormatClipCheckJson(const ClipCheckReport& r, bool strict) {
  using J = nlohmann::ordered_json;
  J j;
  j["file"] = r.file.string();
  j["format"] = r.format;
  j["passed"] = r.Passed(strict);
  j["strict"] = strict;
  j["errors"] = r.num_errors();
  j["warnings"] = r.num_warnings();
  J joints = J::array();
  for (size_t k = 0; k < r.joint_names.size(); ++k) joints.push_back({{"name", r.joint_names[k]}, {"parent", r.parents[k]}});
  j["joints"] = joints;
  j["depth"] = r.depth;
  j["end_sites"] = r.end_sites;
  j["channels"] = r.channels;
  if (r.format != "bvh") {
    j["nodes"] = r.nodes;
    j["skins"] = r.skins;
    j["meshes"] = r.meshes;
    j["animations"] = r.animation_names;
    j["keys"] = r.keys;
    j["rotation_keys"] = r.rotation_keys;
    j["min_quaternion_norm"] = r.min_quaternion_norm;
    j["max_quaternion_norm"] = r.max_quaternion_norm;
    j["off_unit_quaternions"] = r.off_unit_quaternions;
  }
  j["frames"] = r.frames;
  j["frame_time_s"] = r.frame_time_s;
  j["non_finite"] = r.non_finite;
  j["flips"] = r.flips;
  j["frames_with_flips"] = r.frames_with_flips;
  const ClipCheckReport::Feet& f = r.feet;
  J feet = {{"checked", f.checked}};
  if (f.checked) {
    feet["map"] = f.map;
    feet["left"] = f.left;
    feet["right"] = f.right;
    feet["up"] = {f.up.x(), f.up.y(), f.up.z()};
    feet["units_per_metre"] = f.units_per_metre;
    feet["unit"] = f.unit;
    feet["lowest_m"] = f.lowest_m;
    feet["ground_m"] = f.ground_m;
    feet["contact_share"] = f.contact_share;
    feet["contacts"] = f.contacts;
    feet["contact_frames"] = f.contact_frames;
    feet["skating_share"] = f.skating_share;
    feet["mean_slide_m"] = f.mean_slide_m;
    feet["max_slide_m"] = f.max_slide_m;
  } else {
    feet["why_not"] = f.why_not;
  }
  j["feet"] = feet;
  using V = ClipCheckReport::Validator;
  const char* states[] = {"not_applicable", "not_installed", "ran", "failed"};
  J v = {{"state", states[static_cast<int>(r.validator.state)]}};
  if (r.validator.state == V::State::kRan) {
    v["errors"] = r.validator.errors;
    v["warnings"] = r.validator.warnings;
    v["infos"] = r.validator.infos;
    v["hints"] = r.validator.hints;
  }
  if (!r.validator.detail.empty()) v["detail"] = r.validator.detail;
  j["validator"] = v;
  j["notes"] = r.notes;
  J issues = J::array();
  for (const CheckIssue& i : r.issues) issues.push_back({{"severity", SeverityName(i.severity)}, {"code", i.code}, {"message", i.message}, {"frame", i.frame}});
  j["issues"] = issues;
  return j.dump(2) + "\n";
}

}  // namespace geomocap::check
