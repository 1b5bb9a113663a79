// The live pose as VMC protocol messages (OSC over UDP, liblo), for VTuber tools and engines
// (protocol.vmc.info: the "Performer" side, sending to a "Marionette", commonly on port 39539).
// One OSC bundle per frame:
//
//   /VMC/Ext/Root/Pos "root" 0 0 0  0 0 0 1   the model's root at the origin
//   /VMC/Ext/Bone/Pos NAME p.x p.y p.z q.x q.y q.z q.w   per Unity humanoid bone the rig has
//   /VMC/Ext/OK 1                             the model is loaded
//   /VMC/Ext/T TIME                           seconds since the first frame
//
// NAME is the Unity HumanBodyBones name of the joint at each role (UnityHumanBoneName); p is
// the bone's local position (Hips: the hips' world position; the others their rest offset), q
// its local rotation with the rest pose identity (a normalised humanoid), both in Unity's
// left-handed axes: our right-handed +Y up, +Z forward frame with X mirrored (x -> -x; a
// quaternion (x, y, z, w) -> (x, -y, -z, w)). Metres.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::live {

class VmcSender {
 public:
  // `host_port` "HOST:PORT". InvalidArgument for a malformed one; IoError naming it when the
  // host cannot be resolved or is unreachable (no route to it), or when a first message
  // ("/VMC/Ext/OK 0": no model loaded yet) cannot be sent. A reachable host where nothing
  // listens is not an error: UDP cannot tell, and a VTuber tool may start later.
  static StatusOr<std::unique_ptr<VmcSender>> Open(const std::string& host_port);
  ~VmcSender();
  VmcSender(const VmcSender&) = delete;
  VmcSender& operator=(const VmcSender&) = delete;

  // The skeleton the poses are on and its roles (once its proportions are known: the first
  // frame). NotFound/DataError from rig::ResolveBoneMap.
  Status SetSkeleton(const rig::Skeleton& skeleton, const rig::BoneMap& map);
  bool has_skeleton() const { return !skeleton_.joints.empty(); }
  // One frame's bundle. IoError naming the destination when the system refuses to send it.
  Status Send(const rig::Pose& pose, double time_s);
  long sent() const { return sent_; }
  // The bones sent, in order: (Unity name, our joint).
  const std::vector<std::pair<std::string, int>>& bones() const { return bones_; }

 private:
  VmcSender() = default;
  struct Address;
  std::unique_ptr<Address> address_;
  std::string where_;
  rig::Skeleton skeleton_;
  std::vector<std::pair<std::string, int>> bones_;
  long sent_ = 0;
};

}  // namespace geomocap::live
