// Motions for synthetic sequences: any BVH clip through a bone map, and procedural clips on the
// vitruvian rig analogous to the thesis's synthetic sequences (3.5: "dodge", fast athletic
// moves; "ballet", a spin with the camera coming closer; "barbecue" is approximated by "wave").
//
// Every clip becomes a subject in the world frame of DESIGN.md (metres, Y up, facing +Z) by
// PrepareMotion: the file's axes are turned so that its up is +Y, the clip is scaled so that
// the standing height measured along its bones equals the wanted height (which takes care of
// the unit: CMU's 1/0.45 inch, Bandai-Namco's centimetres, the rig's fractions of height),
// turned about Y so that the subject faces the front camera at the first frame, and put on the
// floor at the origin.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/synth/body.h"

namespace geomocap::synth {

struct MotionOptions {
  int num_frames = 0;            // 0 = the motion's natural length (DefaultFrames)
  double frame_rate_hz = 30;     // > 0
  // 0 = the canonical motion; any other value varies amplitudes (+-15 %) and phases a little,
  // deterministically (same seed, same clip on every platform: own hash, no <random>).
  uint64_t seed = 0;
};

// "dodge", "ballet", "wave", "jumping_jacks", "walk", "wheelchair".
const std::vector<std::string>& ProceduralMotionNames();

// Frames of the motion's natural length at `frame_rate_hz` (dodge 6 s, ballet 6 s, wave 4 s,
// jumping_jacks 4 s, walk 5 s, wheelchair 6 s).
int DefaultFrames(const std::string& motion, double frame_rate_hz);

// The camera schedule the motion was designed with: ballet's camera comes closer (distance
// factor 1 -> 0.6); every other motion keeps it fixed (1 -> 1).
void DefaultDistanceSchedule(const std::string& motion, double* start, double* end);

// A procedural motion on `rig` (the vitruvian rig, rigs/vitruvian.json: joint names and units,
// fractions of height). Rotations are smooth functions of time (sums of sinusoids and smooth
// steps), clamped to the rig's limits; the root height follows the legs so that the supporting
// foot stays on the floor. InvalidArgument for an unknown name or bad options, NotFound when
// the rig lacks a joint the motion drives.
StatusOr<rig::Clip> MakeProceduralMotion(const std::string& name, const rig::RigDefinition& rig,
                                         const MotionOptions& options);

// How a clip's subject is turned.
enum class Facing {
  kFrontCamera,  // about the up axis, so that the first frame's hips face +Z (left hip on +X)
  kFileAxes,     // the bone map's "forward" becomes +Z, nothing measured
};

struct PrepareOptions {
  double height_m = 1.75;  // standing height of the subject, metres, > 0
  Facing facing = Facing::kFrontCamera;
  // Limbs (everything below the shoulders and hips) scaled by this about their root joint:
  // LimbLengthFactor(BodyShape::kChild) = 0.85 for child proportions; 1 otherwise.
  double limb_length_factor = 1.0;
};

// A clip turned into a subject: the clip in file units and axes plus the similarity that takes
// it to the world frame.
struct PreparedMotion {
  rig::Clip clip;               // limb factor applied to offsets and per-joint translations
  rig::ResolvedBoneMap map;     // roles on clip.skeleton
  Eigen::Affine3d file_to_world = Eigen::Affine3d::Identity();  // rotation * uniform scale + shift
  double measured_height = 0;   // file units (MeasureHeight, before the limb factor)
  double height_m = 1.75;
  // Tips the file does not give: a head top or hand tip whose End Site has (next to) no length,
  // as in CMU and Bandai-Namco files, is placed this far beyond its joint along the bone
  // leading into it (neck -> head, elbow -> wrist): 13 % and 10 % of the height (vitruvian
  // proportions). 0 = the file's own tip is used.
  double head_top_extension_m = 0;
  double hand_tip_extension_m[2] = {0, 0};  // left, right
};

// Standing height along the bones, in skeleton units: the chain from the head top down to the
// hips plus the left leg from the hip to the ankle, plus 7.5 % for the pelvis drop and the ankle
// height (the vitruvian proportions). A head top with (next to) no length beyond the head joint
// counts as the vitruvian 13 % of the height. Independent of the pose, so rigs whose rest pose is not
// standing (Bandai-Namco's bones all lie along X) measure right too. Bone lengths come from
// `pose`'s per-joint translations when it has them, else the rest offsets.
double MeasureHeight(const rig::Skeleton& skeleton, const rig::Pose& pose, const rig::ResolvedBoneMap& map);

// InvalidArgument when the clip has no poses or a bad option, plus ResolveBoneMap's errors.
StatusOr<PreparedMotion> PrepareMotion(rig::Clip clip, const rig::BoneMap& map, const PrepareOptions& options);

// One frame of a subject in the world frame.
struct SubjectFrame {
  std::vector<Eigen::Vector3d> joints;  // metres, world; one per skeleton joint
  RolePoints roles;                     // metres, world
};
// Reused buffers of SubjectAt.
struct SubjectContext {
  rig::Pose pose;
  std::vector<Eigen::Isometry3d> world;
};

// The subject at `time_s` (SampleClip: clamped, slerped). Allocates nothing once warm.
void SubjectAt(const PreparedMotion& motion, double time_s, SubjectContext* context, SubjectFrame* out);

}  // namespace geomocap::synth
