// BVH export of a clip (issue "Exporters"): what mocap tools, Blender, MotionBuilder and
// retargeters read.
//
//   HIERARCHY  ROOT and JOINTs with OFFSETs along the bones: export_skeleton.h's joints, the same
//              names and count as every other format writes, so the tips (head top, fingertips,
//              toe tips) and End Sites read from a BVH are leaf JOINTs ("HeadTop_End",
//              "<joint>_End"), each closed by a zero End Site as Mixamo's BVH files do; 6
//              channels on the root (positions, then rotations), 3 rotations elsewhere (6
//              everywhere when the clip animates per-joint translations), one rotation order
//              for the whole file
//   MOTION     "Frames:" equal to the number of lines, "Frame Time:", Euler angles in degrees
//              decomposed in the file's order with continuity (each frame's angles the triple
//              nearest the previous frame's, unwrapped: no 180-degree flips), fixed precision,
//              numbers formatted without the locale (std::to_chars)
//   rest pose  every rotation 0 is the skeleton's rest pose (a T-pose for the vitruvian rig);
//              the root OFFSET is its rest position (the hip height); optionally frame 0 is
//              that pose, for characterisation tools
//   target     a preset fixes the file's up axis, the direction the subject faces, the unit
//              and the bone names, so that a tool's DEFAULT importer shows the subject upright,
//              facing the viewer, at real height (docs/EXPORT.md says what each importer does)
//
// The clip is in DESIGN.md's frame: metres, Y up, the subject facing +Z (rig/skeleton.h). The
// axis change is a rotation R of the whole clip: offsets and the root's path become R x, every
// local rotation R q R^-1, so joint frames stay aligned with the file's axes and world
// positions are R times ours, scaled by the unit.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "geomocap/core/status.h"
#include "geomocap/exporters/byte_sink.h"
#include "geomocap/exporters/joint_names.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::exporters {

// Where the subject stands in the file: its up axis, the direction it faces, and the unit.
struct FileAxes {
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  double units_per_metre = 1;  // 100: centimetres
};

struct TargetPreset {
  const char* name;
  FileAxes axes;
  BoneNames names;
  const char* importer;  // what the tool's default importer does with it (for --help and docs)
  // The tool's BVH reader adds a joint's OFFSET to its position channels instead of taking the
  // channels for the position (three.js's BVHLoader): the file's OFFSETs are 0 where there are
  // position channels, so that both readings agree.
  bool reader_adds_offset_to_positions = false;
};

// blender (the default), unity, unreal, mixamo, three; nullptr for anything else.
const TargetPreset* FindTargetPreset(const std::string& name);

// "+Y", "-Z", ... for a unit axis; "?" for anything else.
std::string AxisName(const Eigen::Vector3d& axis);
// "m", "cm", or "<units per metre> units a metre".
std::string UnitName(double units_per_metre);
// What a file holds, for stderr and reports: "+Y up, facing +Z, in metres".
std::string DescribeAxes(const FileAxes& axes);
// "blender, unity, unreal, mixamo, three".
std::string TargetPresetNames();
// "+X", "-Y", ... -> unit vector; false for anything else.
bool ParseAxis(const std::string& text, Eigen::Vector3d* axis);

struct BvhExportOptions {
  rig::RotationOrder order = rig::RotationOrder::kZXY;
  FileAxes axes;
  BoneNames names = BoneNames::kRetarget;
  // Roles of the clip's skeleton, for kRetarget (e.g. rigs/maps/vitruvian.json); without one,
  // the skeleton's own names are kept.
  const rig::BoneMap* map = nullptr;
  bool tpose_first_frame = false;  // frame 0 the rest pose, the clip from frame 1
  int decimals = 6;                // digits after the point, 1..9
  // OFFSET 0 0 0 on every joint with position channels (the root; every joint of a clip with
  // per-joint translations): the position channels alone place it, whether a reader replaces
  // the OFFSET with them (the BVH convention) or adds them to it (three.js). The rest pose then
  // has the hips at the origin. TargetPreset::reader_adds_offset_to_positions sets it.
  bool zero_position_offsets = false;
};

// The options a preset gives (axes, names, the OFFSET rule); order, map and the rest as given.
void ApplyPreset(const TargetPreset& preset, BvhExportOptions* options);

// The file's text. InvalidArgument naming the problem: an invalid clip (rig::Clip::Validate:
// a non-finite value, a duplicate joint name, ...), no frames, bad options (up and forward not
// perpendicular unit axes, a unit that is not positive, decimals outside 1..9).
StatusOr<std::string> FormatBvh(const rig::Clip& clip, const BvhExportOptions& options);

// FormatBvh's bytes handed to `sink` some 64 kB at a time instead of as one string, so that the
// text of a long clip (an hour at 25 fps: about 50 MB) is never whole in memory
// (docs/PERFORMANCE.md, "Long inputs"). The same bytes and errors as FormatBvh; on an error
// nothing has been handed to `sink`.
Status StreamBvh(const rig::Clip& clip, const BvhExportOptions& options, const ByteSink& sink);

// FormatBvh written atomically to `path` (a temporary file renamed at the end): on any error
// nothing is left at `path`.
Status WriteBvh(const std::filesystem::path& path, const rig::Clip& clip, const BvhExportOptions& options);

}  // namespace geomocap::exporters
