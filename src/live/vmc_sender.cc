#include "vmc_sender.h"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>

#include <lo/lo.h>

#include "geomocap/live/pose_message.h"

namespace geomocap::live {

struct VmcSender::Address {
  lo_address address = nullptr;
  ~Address() {
    if (address != nullptr) lo_address_free(address);
  }
};

VmcSender::~VmcSender() = default;

StatusOr<std::unique_ptr<VmcSender>> VmcSender::Open(const std::string& host_port) {
  const size_t colon = host_port.rfind(':');
  int port = 0;
  if (colon == std::string::npos || colon == 0) return InvalidArgumentError("--vmc '" + host_port + "': expected HOST:PORT (e.g. 127.0.0.1:39539)");
  const std::string host = host_port.substr(0, colon), port_text = host_port.substr(colon + 1);
  const auto r = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (r.ec != std::errc() || r.ptr != port_text.data() + port_text.size() || port < 1 || port > 65535) {
    return InvalidArgumentError("--vmc '" + host_port + "': expected HOST:PORT with a port in 1-65535");
  }
  // Resolved and routed here, so that a typo fails at once and not at the first frame.
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), port_text.c_str(), &hints, &found); rc != 0) {
    return IoError("--vmc " + host_port + ": cannot resolve '" + host + "': " + ::gai_strerror(rc));
  }
  const int probe = ::socket(found->ai_family, SOCK_DGRAM, 0);
  const int connected = probe < 0 ? -1 : ::connect(probe, found->ai_addr, found->ai_addrlen);
  const int error = errno;
  if (probe >= 0) ::close(probe);
  ::freeaddrinfo(found);
  if (connected != 0) return IoError("--vmc " + host_port + ": unreachable: " + std::strerror(error));

  std::unique_ptr<VmcSender> s(new VmcSender());
  s->where_ = host_port;
  s->address_ = std::make_unique<Address>();
  s->address_->address = lo_address_new(host.c_str(), port_text.c_str());
  if (s->address_->address == nullptr) return IoError("--vmc " + host_port + ": liblo cannot make the address");
  // liblo resolves at the first send: one now, "no model loaded yet" in the protocol's terms,
  // so that an address it cannot use (an IPv6 one on an IPv4-only liblo) fails before the work.
  if (lo_send(s->address_->address, "/VMC/Ext/OK", "i", 0) < 0) {
    return IoError("--vmc " + host_port + ": cannot send: " + lo_address_errstr(s->address_->address));
  }
  return s;
}

Status VmcSender::SetSkeleton(const rig::Skeleton& skeleton, const rig::BoneMap& map) {
  GEOMOCAP_ASSIGN_OR_RETURN(const rig::ResolvedBoneMap resolved, rig::ResolveBoneMap(map, skeleton));
  bones_.clear();
  for (int r = 0; r < rig::kNumBoneRoles; ++r) {
    const char* name = UnityHumanBoneName(static_cast<rig::BoneRole>(r));
    const rig::ResolvedBonePoint& p = resolved[static_cast<size_t>(r)];
    if (name == nullptr || p.end_site || p.joint < 0) continue;
    bones_.emplace_back(name, p.joint);
  }
  skeleton_ = skeleton;
  return Status::Ok();
}

Status VmcSender::Send(const rig::Pose& pose, double time_s) {
  if (pose.local_rotations.size() != skeleton_.joints.size()) return InternalError("--vmc: a pose of another skeleton");
  lo_bundle bundle = lo_bundle_new(LO_TT_IMMEDIATE);
  auto add = [&](const char* path, lo_message m) { lo_bundle_add_message(bundle, path, m); };
  // (liblo's variadic lo_message_add would promote every float to double: one call per value.)
  auto transform = [](const char* name, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    lo_message m = lo_message_new();
    lo_message_add_string(m, name);
    for (const double v : {-p.x(), p.y(), p.z(), q.x(), -q.y(), -q.z(), q.w()}) lo_message_add_float(m, static_cast<float>(v));
    return m;
  };
  add("/VMC/Ext/Root/Pos", transform("root", Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()));
  for (const auto& [name, joint] : bones_) {
    const size_t j = static_cast<size_t>(joint);
    const Eigen::Vector3d p = joint == 0 ? pose.root_translation : skeleton_.joints[j].rest_offset;
    const Eigen::Quaterniond& q = pose.local_rotations[j];
    add("/VMC/Ext/Bone/Pos", transform(name.c_str(), p, q));
  }
  lo_message ok = lo_message_new();
  lo_message_add_int32(ok, 1);
  add("/VMC/Ext/OK", ok);
  lo_message t = lo_message_new();
  lo_message_add_float(t, static_cast<float>(time_s));
  add("/VMC/Ext/T", t);
  const int rc = lo_send_bundle(address_->address, bundle);
  // The bundle owns its messages and its copies of their paths: its recursive free releases
  // both (freeing the messages, then lo_bundle_free, leaked the paths: 22 a frame, found by
  // LeakSanitizer in LiveCli.StreamVmcAndRecordingAgreeFrameForFrame).
  lo_bundle_free_recursive(bundle);
  if (rc < 0) return IoError("--vmc " + where_ + ": cannot send: " + lo_address_errstr(address_->address));
  ++sent_;
  return Status::Ok();
}

}  // namespace geomocap::live
