// `geomocap check`: is a BVH or glTF/GLB clip (ours or anyone's) sound enough to import?
//
// What is checked, and why each matters to someone about to import a clip made from video:
//
//   structure    BVH: joints, hierarchy, channels, frames, frame time (the strict reader,
//                rig/bvh_reader.h). glTF: nodes, skins, meshes, animations (tinygltf), the
//                skeleton and animation as exporters::ReadGltfClip samples them
//   non-finite   NaN or Inf anywhere in the motion. BVH: each value named by frame (0-based,
//                with the file's line), joint and channel; the reader would refuse the whole
//                file at the first one, so they are found first and held at the previous
//                frame's value for the checks below. glTF: each animation key by animation,
//                channel, node, path and key index, from the raw accessor values
//   quaternions  glTF rotation outputs as stored (not as sampled: the reader normalises):
//                |q| off 1 by more than `quaternion_warn` is a warning (viewers normalise, or
//                interpolate slightly off), by more than `quaternion_error` an error (a zero
//                or wildly scaled quaternion plays as garbage or not at all)
//   flips        a joint whose local rotation turns more than `flip_deg` between consecutive
//                frames: a flipped bone, the commonest artefact of fitted mocap (a twist solved
//                on the wrong side). Sign-agnostic (q and -q are one rotation, so the sign
//                flips common in converted files are not flips)
//   feet         the feet through the bone map (a map file, or retarget::AutoBoneMap): per
//                frame each foot's lowest point (ankle or toe role) along the clip's up axis
//                (retarget::CanonicalAxes' up: the file's axis nearest hips-to-head at rest).
//                The ground is estimated as the 10th percentile of each frame's lowest foot
//                (robust to a few frames through the floor, right for any clip whose feet are
//                down a tenth of the time); a ground more than `contact_height_m` from the
//                plane through the origin is a warning (importers stand the subject on that
//                plane: it will float or sink). A foot is in contact while within
//                `contact_height_m` of the ground; it skates in a contact frame where it moved
//                horizontally more than `skate_distance_m` per 1/`skate_rate_hz` s since the
//                previous frame (the foot-skating ratio of GMD, Karunratanakul et al. 2023:
//                5 cm, 2.5 cm at 20 fps; scaled by rate so a 120 fps clip is judged like a
//                20 fps one). The slide of a contact (a run of contact frames) is its foot's
//                horizontal travel from its first frame to its last
//   validator    glTF: the Khronos glTF-Validator when node and the validator package are
//                there (ClipCheckOptions::validator_module); its errors are errors, its
//                warnings warnings
//
// Units: glTF is metres by rule. A BVH's unit is guessed from its standing height (head top
// above the lowest foot at rest): 1-2.5 is metres, 40-100 inches, 100-250 centimetres,
// 1000-2500 millimetres, anything else (CMU's 1/0.45 inch) is scaled to a 1.75 m subject.
//
// Errors (the file is not sound) and warnings (it plays, but look) go in
// ClipCheckReport::issues; only a file that cannot be read at all is a Status error.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomocap/core/status.h"

namespace geomocap::check {

struct ClipCheckOptions {
  std::string map = "auto";         // bone map file (rigs/maps/*.json) for the feet, or "auto"
  int animation = 0;                // which of a glTF's animations is the clip
  double flip_deg = 90;             // a local rotation turning more than this between frames: a flip
  double contact_height_m = 0.05;   // a foot within this of the ground is in contact
  double skate_distance_m = 0.025;  // ... and skates when it moves more than this horizontally
  double skate_rate_hz = 20;        // ... per 1/this s (0: per frame at the clip's own rate)
  // A warning when more contact frames than this share skate. The measure also counts a
  // swinging foot passing within contact_height_m of the floor, so sound mocap scores well
  // above 0: CMU walks and dances 0.10-0.31, Bandai-Namco walks 0.46-0.49; an in-place walk
  // cycle whose feet slide back (Khronos CesiumMan) 0.82.
  double max_skating_share = 0.5;
  double units_per_metre = 0;       // a BVH's unit; 0: guessed from the standing height
  double quaternion_warn = 1e-3;    // | |q| - 1 | above this: a warning
  double quaternion_error = 0.1;    // ... above this: an error
  int max_listed = 10;              // most NaN values, flips, validator messages listed one by one
  // The Khronos validator for glTF files: the node executable and the gltf-validator package
  // folder (tests/js/node_modules/gltf-validator). Either empty or missing: skipped, and the
  // report says so.
  std::filesystem::path node;
  std::filesystem::path validator_module;

  // False with `error` set for a non-positive threshold or tolerance, or warn > error.
  bool IsValid(std::string* error) const;
};

enum class IssueSeverity { kError, kWarning };

struct CheckIssue {
  IssueSeverity severity = IssueSeverity::kError;
  // A stable key for machines: "non_finite", "quaternion_norm", "key_times", "flip", "skating",
  // "ground_offset", "no_feet", "validator", "reader", "frame_time", "no_frames".
  std::string code;
  std::string message;  // names the frame or key, the joint or node, the channel
  int frame = -1;       // the frame (BVH) or key (glTF) when there is one
};

struct ClipCheckReport {
  std::filesystem::path file;
  std::string format;  // "bvh", "glb", "gltf"

  // Structure. Joints as the clip sees them (a BVH's joints, a glTF skin's), parents by index.
  std::vector<std::string> joint_names;
  std::vector<int> parents;
  int depth = 0;      // the longest root-to-leaf chain, the root being 1
  int end_sites = 0;  // BVH End Sites (for glTF, leaf nodes the reader turned into end sites)
  int channels = 0;   // BVH: channels a frame; glTF: animation channels of the checked animation
  // glTF only.
  int nodes = 0, skins = 0, meshes = 0, animations = 0;
  std::vector<std::string> animation_names;
  int keys = 0;  // keys summed over the checked animation's channels
  int frames = 0;
  double frame_time_s = 0;  // seconds; for glTF the sampled rate's (the median key step)

  int non_finite = 0;  // NaN/Inf values (BVH) or keys (glTF)

  // glTF rotation outputs.
  int rotation_keys = 0;
  double min_quaternion_norm = 1, max_quaternion_norm = 1;
  int off_unit_quaternions = 0;  // beyond quaternion_warn

  int flips = 0;              // (joint, frame) pairs turning more than flip_deg
  int frames_with_flips = 0;

  struct Feet {
    bool checked = false;
    std::string why_not;          // when not checked: the bone map's or the rest pose's problem
    std::string map = "auto";     // "auto", "vrm humanoid" or the map file
    std::string left, right;      // the ankle joints found
    Eigen::Vector3d up = Eigen::Vector3d::UnitY();  // file axes
    double units_per_metre = 1;
    std::string unit;             // "metres", "centimetres", ..., "scaled to a 1.75 m subject"
    double lowest_m = 0;          // the lowest foot point over the clip, above the origin plane
    double ground_m = 0;          // the ground estimate, above the origin plane
    double contact_share = 0;     // frames with a foot in contact / frames
    int contacts = 0;             // runs of contact frames, both feet
    int contact_frames = 0;       // (foot, frame) pairs in contact
    double skating_share = 0;     // contact frames skating / contact frames
    double mean_slide_m = 0;      // horizontal travel per contact, mean
    double max_slide_m = 0;
  } feet;

  struct Validator {
    enum class State { kNotApplicable, kNotInstalled, kRan, kFailed } state = State::kNotApplicable;
    std::string detail;  // kFailed: what went wrong running it; kNotInstalled: what is missing
    int errors = 0, warnings = 0, infos = 0, hints = 0;
  } validator;

  std::vector<std::string> notes;  // what the readers read approximately or ignored
  std::vector<CheckIssue> issues;

  int num_errors() const;
  int num_warnings() const;
  // No error, and with `strict` no warning either.
  bool Passed(bool strict) const;
};

// Checks the clip at `path`, whose format is recognised by its first bytes (a BVH's
// "HIERARCHY", a GLB's "glTF" magic, a .gltf's JSON), not its name. NotFound or IoError when
// it cannot be read; DataError naming the file for one that is no clip (neither format, a
// truncated GLB, a BVH the reader refuses at a line, a glTF with neither skin nor animation);
// InvalidArgument for bad options or a map file that does not load.
StatusOr<ClipCheckReport> CheckClipFile(const std::filesystem::path& path, const ClipCheckOptions& options = {});

// The report for people: a few lines per section, every issue on its own line, and the
// verdict (Passed(strict)) last.
std::string FormatClipCheckText(const ClipCheckReport& report, bool strict = false);
// The report for machines: one JSON object (keys as the struct's fields, "issues" an array of
// {"severity", "code", "message", "frame"}), "passed" (Passed(strict)) and "strict" included.
std::string FormatClipCheckJson(const ClipCheckReport& report, bool strict = false);

}  // namespace geomocap::check
