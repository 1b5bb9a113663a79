// BVH text -> rig::ParseBvh; a clip that reads is also posed (forward kinematics of every
// frame) and written back, and the written text must read again with the same frame count.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_util.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  rig::BvhReadOptions options;
  options.max_joints = 128;  // bounds the work per input; real limits are tested in rig/
  auto read = rig::ParseBvh(fuzz::AsText(data, size), "fuzz.bvh", options);
  if (!read.ok()) return 0;
  const rig::Clip& clip = read->clip;
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  for (const rig::Pose& pose : clip.poses)
    if (!rig::ComputeWorldTransforms(clip.skeleton, pose, world)) std::abort();  // the reader sized it
  exporters::BvhExportOptions write_options;
  auto text = exporters::FormatBvh(clip, write_options);
  if (!text.ok()) return 0;
  auto again = rig::ParseBvh(*text, "fuzz-rewritten.bvh", options);
  if (!again.ok() || again->clip.poses.size() != clip.poses.size()) std::abort();
  return 0;
}
