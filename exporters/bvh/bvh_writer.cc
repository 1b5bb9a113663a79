#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/export_check.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "geomocap/core/atomic_file.h"
#include "geomocap/exporters/export_skeleton.h"
#include "geomocap/exporters/number_format.h"

namespace geomocap::exporters {
namespace {

const TargetPreset kPresets[] = {
    {"blender", {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 1}, BoneNames::kRetarget,
     "Blender's BVH importer (File > Import > Motion Capture) defaults to Forward -Z, Up Y and scale 1: it turns the "
     "file's Y up into Blender's Z up, the subject stands upright facing the front view (-Y), at real height in metres"},
    {"unity", {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 1}, BoneNames::kRetarget,
     "Unity is Y up, +Z forward, metres; its BVH importers (there is none built in) keep the file's axes, so the "
     "subject faces +Z, the default camera's view direction reversed"},
    {"unreal", {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(), 100}, BoneNames::kRetarget,
     "Unreal is Z up and centimetres; its skeletal assets face +Y (the mannequin does), so the file is Z up, facing +Y, "
     "in centimetres"},
    {"mixamo", {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 100}, BoneNames::kRetarget,
     "Mixamo's rigs are Y up, facing +Z, in centimetres, with the bone names of kRetarget (their own without the "
     "'mixamorig:' prefix, which BVH cannot spell)"},
    {"three", {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 1}, BoneNames::kRetarget,
     "three.js (BVHLoader) keeps the file's axes and units: Y up, metres, the subject facing +Z, toward the default "
     "camera; it adds the root's OFFSET to its position channels, so the OFFSET is 0 and the figure stands on the "
     "floor",
     true},
};

// Fixed-point numbers with `decimals` digits after the point, without the locale.
// StreamBvh hands its text over in pieces of about this size.
constexpr size_t kFlushBytes = size_t{1} << 16;

struct NumberFormat {
  explicit NumberFormat(int d) : decimals(d), zero(0.5 * std::pow(10.0, -d)) {}
  int decimals;
  double zero;  // below this in magnitude a number prints as 0, never "-0.000000"
  void Append(double v, std::string* out) const {
    if (std::abs(v) < zero) v = 0;
    AppendFixed(v, decimals, out);
  }
};

bool ValidAxes(const FileAxes& a) {
  return std::abs(a.up.norm() - 1) < 1e-9 && std::abs(a.forward.norm() - 1) < 1e-9 && std::abs(a.up.dot(a.forward)) < 1e-9 &&
         a.units_per_metre > 0 && std::isfinite(a.units_per_metre);
}

// Ours -> the file's: Y -> up, Z -> forward, X -> up x forward (right-handed both).
Eigen::Matrix3d AxisRotation(const FileAxes& a) {
  Eigen::Matrix3d m;
  m.col(0) = a.up.cross(a.forward);
  m.col(1) = a.up;
  m.col(2) = a.forward;
  return m;
}

}  // namespace

const TargetPreset* FindTargetPreset(const std::string& name) {
  for (const TargetPreset& p : kPresets) {
    if (name == p.name) return &p;
  }
  return nullptr;
}

std::string TargetPresetNames() {
  std::string out;
  for (const TargetPreset& p : kPresets) out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

std::string AxisName(const Eigen::Vector3d& axis) {
  for (int k = 0; k < 3; ++k) {
    for (const double sign : {1.0, -1.0}) {
      if ((axis - sign * Eigen::Vector3d::Unit(k)).norm() < 1e-9) return std::string(sign > 0 ? "+" : "-") + "XYZ"[k];
    }
  }
  return "?";
}

std::string UnitName(double units_per_metre) {
  if (units_per_metre == 1) return "m";
  if (units_per_metre == 100) return "cm";
  std::string out;
  AppendFixed(units_per_metre, 3, &out);
  return out + " units a metre";
}

std::string DescribeAxes(const FileAxes& axes) {
  const std::string unit = UnitName(axes.units_per_metre);
  return AxisName(axes.up) + " up, facing " + AxisName(axes.forward) + ", in " +
         (unit == "m" ? std::string("metres") : unit == "cm" ? std::string("centimetres") : unit);
}

void ApplyPreset(const TargetPreset& preset, BvhExportOptions* options) {
  options->axes = preset.axes;
  options->names = preset.names;
  options->zero_position_offsets = preset.reader_adds_offset_to_positions;
}

bool ParseAxis(const std::string& text, Eigen::Vector3d* axis) {
  if (text.size() != 2 || (text[0] != '+' && text[0] != '-')) return false;
  const int k = text[1] == 'X' ? 0 : text[1] == 'Y' ? 1 : text[1] == 'Z' ? 2 : -1;
  if (k < 0) return false;
  *axis = (text[0] == '+' ? 1.0 : -1.0) * Eigen::Vector3d::Unit(k);
  return true;
}

StatusOr<std::string> FormatBvh(const rig::Clip& clip, const BvhExportOptions& options) {
  std::string text;
  GEOMOCAP_RETURN_IF_ERROR(StreamBvh(clip, options, [&text](std::string_view bytes) { text.append(bytes); }));
  return text;
}

Status StreamBvh(const rig::Clip& clip, const BvhExportOptions& options, const ByteSink& sink) {
  if (!ValidAxes(options.axes)) {
    return InvalidArgumentError("BVH export: up and forward must be perpendicular unit axes and the unit positive");
  }
  GEOMOCAP_RETURN_IF_ERROR(CheckClipForExport(clip, "BVH", options.axes.units_per_metre, StoredAs::kDouble));
  if (options.decimals < 1 || options.decimals > 9) return InvalidArgumentError("BVH export: decimals must be in 1..9");
  const rig::Skeleton& s = clip.skeleton;
  // The one skeleton of every format (export_skeleton.h): every joint a JOINT, End Sites as leaf
  // JOINTs named like the other formats' leaves, each leaf closed by a zero End Site.
  const ExportSkeleton layout = MakeExportSkeleton(s, options.names, options.map, BoneAxes::kWorld);
  const size_t total = static_cast<size_t>(layout.size());
  const Eigen::Matrix3d rot = AxisRotation(options.axes);
  const Eigen::Quaterniond qrot(rot);
  const double unit = options.axes.units_per_metre;
  const bool all_positions = std::any_of(clip.poses.begin(), clip.poses.end(), [](const rig::Pose& p) { return !p.local_translations.empty(); });
  const std::array<int, 3> ax = rig::RotationAxes(options.order);
  const NumberFormat number_format(options.decimals);

  std::string out = "HIERARCHY\n";
  std::string rotations;  // "Zrotation Xrotation Yrotation": the order's name letter by letter
  for (const char* c = rig::RotationOrderName(options.order); *c != '\0'; ++c) rotations += std::string(rotations.empty() ? "" : " ") + *c + "rotation";
  auto vec = [&](const Eigen::Vector3d& v) {
    const Eigen::Vector3d f = unit * (rot * v);
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      number_format.Append(f[k], &out);
    }
  };
  // Depth-first in the skeleton's order (children listed in index order), as the MOTION
  // columns must follow the HIERARCHY's.
  std::vector<int> order;
  auto write = [&](auto&& self, int j, int depth) -> void {
    const std::string indent(static_cast<size_t>(depth), '\t');
    const size_t u = static_cast<size_t>(j);
    out += indent + (j == 0 ? "ROOT " : "JOINT ") + layout.joints[u].name + "\n" + indent + "{\n" + indent + "\tOFFSET";
    const bool positions = j == 0 || all_positions;
    vec(positions && options.zero_position_offsets ? Eigen::Vector3d::Zero() : layout.joints[u].offset);
    out += "\n" + indent + "\tCHANNELS " + (positions ? "6 Xposition Yposition Zposition " : "3 ") + rotations + "\n";
    order.push_back(j);
    for (int c : layout.children[u]) self(self, c, depth + 1);
    if (layout.children[u].empty()) {
      out += indent + "\tEnd Site\n" + indent + "\t{\n" + indent + "\t\tOFFSET";
      vec(Eigen::Vector3d::Zero());
      out += "\n" + indent + "\t}\n";
    }
    out += indent + "}\n";
  };
  write(write, 0, 0);

  const int frames = clip.num_frames() + (options.tpose_first_frame ? 1 : 0);
  out += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: ";
  NumberFormat(8).Append(clip.frame_time_s, &out);
  out += '\n';
  std::vector<Eigen::Vector3d> previous(total, Eigen::Vector3d::Zero());
  const double to_deg = 180 / std::numbers::pi;
  auto line = [&](const rig::Pose& pose, bool rest) {
    bool first = true;
    auto number = [&](double v) {
      if (!first) out += ' ';
      first = false;
      number_format.Append(v, &out);
    };
    for (int j : order) {
      const size_t u = static_cast<size_t>(j);
      const int joint = layout.joints[u].joint;  // -1: an End Site leaf, at rest whatever the pose
      if (j == 0 || all_positions) {
        Eigen::Vector3d t = layout.joints[u].offset;
        if (!rest && joint >= 0) {
          t = j == 0 ? pose.root_translation : (pose.local_translations.empty() ? t : pose.local_translations[static_cast<size_t>(joint)]);
        }
        const Eigen::Vector3d f = unit * (rot * t);
        for (int k = 0; k < 3; ++k) number(f[k]);
      }
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      if (!rest && joint >= 0) {
        const Eigen::Quaterniond q = qrot * pose.local_rotations[static_cast<size_t>(joint)] * qrot.conjugate();
        e = rig::QuaternionToEuler(q, options.order, previous[u]);
        previous[u] = e;
      }
      for (const int a : ax) number(e[a] * to_deg);
    }
    out += '\n';
    if (out.size() >= kFlushBytes) {
      sink(out);
      out.clear();
    }
  };
  if (options.tpose_first_frame) line(clip.poses.front(), true);
  for (const rig::Pose& pose : clip.poses) line(pose, false);
  if (!out.empty()) sink(out);
  return Status::Ok();
}

Status WriteBvh(const std::filesystem::path& path, const rig::Clip& clip, const BvhExportOptions& options) {
  GEOMOCAP_ASSIGN_OR_RETURN(const std::string text, FormatBvh(clip, options));
  return WriteFileAtomically(path, text).WithContext("BVH export: ");
}

}  // namespace geomocap::exporters
