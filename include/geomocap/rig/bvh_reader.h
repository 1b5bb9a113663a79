// A strict reader for Biovision Hierarchy (BVH) motion files.
//
// Accepted (what real CMU, Bandai-Namco, Mixamo and assimp test files contain):
//  - HIERARCHY with one ROOT, nested JOINTs and "End Site" blocks; tokens separated by any mix
//    of spaces and tabs, Unix or Windows line ends, an optional UTF-8 byte-order mark. Joint
//    names are one token, kept verbatim (':' as in "mixamorig:Hips" is fine).
//  - CHANNELS 3 (Xrotation Yrotation Zrotation in any order) or CHANNELS 6 (those plus
//    Xposition Yposition Zposition, in any order and interleaving), on any joint: the root,
//    or every joint as in Bandai-Namco files. Channel names are case-sensitive, as written by
//    every exporter.
//  - MOTION, "Frames: <n>", "Frame Time: <seconds>", then one line of numbers per frame.
//
// Conversion:
//  - Rotation channels are Euler angles in degrees, composed in the order they are listed:
//    channels "Zrotation Xrotation Yrotation" give the local rotation Rz * Rx * Ry (the joint's
//    RotationOrder records the listing, see skeleton.h).
//  - Position channels replace the joint's OFFSET (the BVH convention; Bandai-Namco files
//    repeat the OFFSET in them). The root's go to Pose::root_translation; when any other joint
//    has position channels every pose carries Pose::local_translations.
//  - Values stay in the file's units and axes: the CMU conversions keep the ASF length unit
//    (1/0.45 inch, about 5.6 cm: the hips stand about 17 units up), Bandai-Namco files are in
//    centimetres; both are Y up, which BVH has by convention but not by rule.
//
// Rejected, each with "<name>:<line>: <what was expected>": a missing HIERARCHY or MOTION
// section, a truncated file, a channel count other than 3 or 6, an unknown or repeated channel
// name, a token that is not a number, a non-finite value, a rotation beyond +-1e6 degrees, a
// frame time below a microsecond, a
// frame line with more or fewer values than the channels declare, fewer frame lines than
// "Frames:" declares, nesting deeper than BvhReadOptions::max_depth, more joints than
// BvhReadOptions::max_joints, a second ROOT (unsupported), a duplicate joint name.
//
// More frame lines than declared: assimp's own test file Boxing_Toes.bvh declares 3069 frames
// and has 3070 lines, so such files exist and other tools load them. This reader keeps the
// frames the header vouches for: it reads the declared count, ignores the extra lines and
// reports them (file, first extra line, how many) in BvhClip::warnings. Fewer lines than
// declared is an error, since the clip would be silently shorter than its header says.
//
// Never throws. Numbers are parsed with std::from_chars (no streams, no locale), so a 2 MB CMU
// clip reads in tens of milliseconds.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::rig {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

// "Xposition", ..., "Zrotation": the spelling in files.
const char* BvhChannelName(BvhChannel channel);

struct BvhReadOptions {
  // Deepest nesting accepted (the root is depth 1). Real human rigs are < 20 deep; the limit
  // rejects hostile or corrupt files before they cost time, and bounds the hierarchy parse.
  int max_depth = kMaxSkeletonDepth;
  // Most joints accepted. The largest real rigs (full fingers and face) have a few hundred.
  int max_joints = kMaxSkeletonJoints;
};

struct BvhClip {
  Clip clip;  // skeleton, frame time and one pose per declared frame
  // The channels of each joint as listed in the file (parallel to clip.skeleton.joints): what
  // a writer needs to reproduce the layout, and what a reader of values needs to map columns.
  std::vector<std::vector<BvhChannel>> channels;
  // Oddities that did not stop the read (e.g. frame lines beyond the declared count).
  std::vector<std::string> warnings;
};

// Reads the BVH file at `path`. NotFound when it cannot be opened, IoError when reading fails,
// DataError (Unsupported for a second ROOT) naming the file and the line otherwise.
StatusOr<BvhClip> ReadBvh(const std::filesystem::path& path, const BvhReadOptions& options = {});

// The same, from text already in memory; `name` stands for the file in messages.
StatusOr<BvhClip> ParseBvh(std::string_view text, const std::string& name, const BvhReadOptions& options = {});

}  // namespace geomocap::rig
