// The live stream's messages (docs/LIVE.md is their reference): JSON text, one object per
// message, each with "version": kProtocolVersion and a "type".
//
//   "skeleton"  once per client, first: the bones (names as our GLB avatar's nodes, parents,
//               rest offsets), the avatar's URL, the image size and frame rate
//   "pose"      one per captured frame: every bone's local rotation (rest = identity, the
//               parent's frame), the root's position, every bone's world position (what a
//               viewer's avatar must show: the forward kinematics of the rotations), the
//               silhouette's outline and the labels in image pixels, the frame's timing
//
// Metres, Y up, the subject facing +Z at rest (our rig's axes, the GLB's); quaternions [x, y, z,
// w]. Formatting reuses the caller's buffers: once warm, a pose message costs no allocation
// but its string's growth.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "geomocap/label/bayes.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::live {

inline constexpr int kProtocolVersion = 1;

// An --avatar bone the page drives: the avatar's node at a role of the bone maps and our bone
// at the same role.
struct AvatarBone {
  std::string role;  // rig::BoneRoleName
  std::string node;  // the avatar's node name, as in its file
  int bone = -1;     // our bone, an index into the skeleton message's bones
};

// What the skeleton message says besides the bones.
struct StreamInfo {
  std::string source;      // the input as the user named it
  double fps = 0;          // Hz, the input's
  cv::Size image_size;     // the front view's, pixels
  std::string avatar_url;  // where the page fetches the avatar ("/avatar.glb")
  std::string avatar_map;  // for --avatar: the bone map's name the page retargets with; "" ours
  std::vector<AvatarBone> avatar_bones;  // for --avatar: the bones the page drives, parents first
  // For --avatar: the direction the avatar faces at rest (its left hip to right hip crossed
  // with +Y), in its file's axes (Y up).
  Eigen::Vector3d avatar_forward = Eigen::Vector3d::UnitZ();
};

// The skeleton message: `names` one per joint of `skeleton` (exporters::ExportJointNames with
// the GLB's options, so that the page finds each bone by its node's name).
std::string FormatSkeletonMessage(const rig::Skeleton& skeleton, std::span<const std::string> names, const StreamInfo& info);

// One frame's content.
struct PoseSample {
  int frame = -1;             // the input's frame index
  long seq = 0;               // messages before this one (gaps in seq at a client: frames it missed)
  double time_s = 0;          // frame / fps
  bool person = false;        // a silhouette was found (false: the pose is the last one held)
  double residual_m = -1;     // the IK's RMS target miss, -1 without a pose
  const rig::Pose* pose = nullptr;                  // null: no pose this frame
  std::span<const Eigen::Isometry3d> world;         // per joint, from ComputeWorldTransforms
  const label::TrackedFrame* labels = nullptr;      // front view; null: none
  const std::vector<cv::Point>* outline = nullptr;  // front silhouette, image pixels; null: none
  double arrival_unix_ms = 0;  // when the frame arrived, ms since 1970 (system clock)
  double sent_unix_ms = 0;     // when the message was handed to the network
  double latency_ms = 0;       // sent - arrival, on the steady clock
  long dropped_input = 0;      // frames the source skipped as stale so far
};

// The pose message into `out` (cleared first; its capacity is kept).
void FormatPoseMessage(const PoseSample& sample, std::span<const std::string> names, std::string* out);

// The front silhouette's outline for the page's corner: the largest outer contour of `mask`
// (CV_8UC1, non-zero = person), simplified to within `tolerance_px`, at most `max_points`
// (every k-th kept past that). Empty without a person.
void SilhouetteOutline(const cv::Mat& mask, double tolerance_px, int max_points, std::vector<cv::Point>* outline);

// VMC (OSC) bone names: the Unity humanoid bone whose joint sits at each role (the upper arm
// starts at the shoulder: kLeftShoulder is "LeftUpperArm"); nullptr for the roles that are end
// points, not bones (head top, hand tips) and for a toe given as an End Site.
const char* UnityHumanBoneName(rig::BoneRole role);

}  // namespace geomocap::live
