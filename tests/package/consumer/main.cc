// The installed package's smoke test (tests/package): load the installed vitruvian rig, pose a
// short clip, write it as BVH and GLB with the installed exporters, read both back and compare
// joint positions; check the BVH with the clip checker (geomocap::check). Exit 0 only when all agree.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/check/clip_check.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace {

namespace fs = std::filesystem;
using geomocap::rig::Clip;

int Fail(const std::string& what) {
  std::fprintf(stderr, "consumer: FAIL: %s\n", what.c_str());
  return 1;
}

// Largest distance between a joint's world origin in `back` and the joint of the same name in
// `clip`, over all frames. Every joint of `back` must be in `clip` (writers may turn leaf
// joints into End Sites, so `back` can have fewer).
double MaxJointDistance(const Clip& clip, const Clip& back) {
  std::vector<Eigen::Isometry3d> wa(clip.skeleton.joints.size()), wb(back.skeleton.joints.size());
  double worst = 0;
  for (int f = 0; f < back.num_frames(); ++f) {
    const auto fi = static_cast<size_t>(f);
    if (!geomocap::rig::ComputeWorldTransforms(clip.skeleton, clip.poses[fi], wa) ||
        !geomocap::rig::ComputeWorldTransforms(back.skeleton, back.poses[fi], wb)) {
      return INFINITY;
    }
    for (size_t j = 0; j < wb.size(); ++j) {
      const int i = clip.skeleton.FindJoint(back.skeleton.joints[j].name);
      if (i < 0) return INFINITY;
      worst = std::max(worst, (wa[static_cast<size_t>(i)].translation() - wb[j].translation()).norm());
    }
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path rigs_dir = CONSUMER_RIGS_DIR;
  const fs::path work = argc > 1 ? fs::path(argv[1]) : fs::temp_directory_path();
  std::printf("consumer: rigs %s\n", rigs_dir.string().c_str());

  auto rig = geomocap::rig::LoadRigJson(rigs_dir / "vitruvian.json");
  if (!rig.ok()) return Fail(rig.status().message());
  const geomocap::rig::Skeleton& skeleton = rig.value().skeleton;
  if (skeleton.num_joints() < 15) return Fail("vitruvian has " + std::to_string(skeleton.num_joints()) + " joints");

  // 12 frames: the root walks along +Z, every joint turns a little about a different axis.
  Clip clip;
  clip.skeleton = skeleton;
  clip.frame_time_s = 1.0 / 30;
  for (int f = 0; f < 12; ++f) {
    geomocap::rig::Pose pose = geomocap::rig::RestPose(skeleton);
    pose.root_translation += Eigen::Vector3d(0, 0, 0.02 * f);
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      const Eigen::Vector3d axis = Eigen::Vector3d(1 + j % 3, (j % 2) - 0.5, 0.3 * (j % 5)).normalized();
      pose.local_rotations[static_cast<size_t>(j)] = Eigen::Quaterniond(Eigen::AngleAxisd(0.03 * f * (1 + j % 4), axis));
    }
    clip.poses.push_back(pose);
  }
  if (const auto status = clip.Validate(); !status.ok()) return Fail(status.message());

  // BVH round trip: our names, ZXY, 6 decimals of degrees.
  const fs::path bvh = work / "consumer.bvh";
  geomocap::exporters::BvhExportOptions bvh_options;
  bvh_options.names = geomocap::exporters::BoneNames::kRig;
  if (const auto status = geomocap::exporters::WriteBvh(bvh, clip, bvh_options); !status.ok()) return Fail(status.message());
  auto read = geomocap::rig::ReadBvh(bvh);
  if (!read.ok()) return Fail(read.status().message());
  const Clip& back = read.value().clip;
  if (back.skeleton.num_joints() < 15 || back.num_frames() != clip.num_frames()) {
    return Fail("BVH read back " + std::to_string(back.skeleton.num_joints()) + " joints, " +
                std::to_string(back.num_frames()) + " frames");
  }
  if (std::abs(back.frame_time_s - clip.frame_time_s) > 1e-6) return Fail("BVH frame time");
  const double bvh_error = MaxJointDistance(clip, back);
  std::printf("consumer: BVH round trip, max joint error %.3g\n", bvh_error);
  if (!(bvh_error < 1e-5)) return Fail("BVH joint positions differ by " + std::to_string(bvh_error));

  // GLB round trip (tinygltf in the installed export_gltf; with export_assimp linked too, this
  // is what the draco filter in geomocapConfig.cmake protects).
  const fs::path glb = work / "consumer.glb";
  geomocap::exporters::GltfExportOptions gltf_options;
  gltf_options.names = geomocap::exporters::BoneNames::kRig;
  gltf_options.body_mesh = false;
  if (const auto status = geomocap::exporters::WriteGltf(glb, clip, gltf_options); !status.ok()) return Fail(status.message());
  auto gltf = geomocap::exporters::ReadGltfClip(glb);
  if (!gltf.ok()) return Fail(gltf.status().message());
  const Clip& gback = gltf.value().clip;
  if (gback.skeleton.num_joints() < 15 || gback.num_frames() != clip.num_frames()) {
    return Fail("GLB read back " + std::to_string(gback.skeleton.num_joints()) + " joints, " +
                std::to_string(gback.num_frames()) + " frames");
  }
  const double gltf_error = MaxJointDistance(clip, gback);
  std::printf("consumer: GLB round trip, max joint error %.3g\n", gltf_error);
  if (!(gltf_error < 1e-5)) return Fail("GLB joint positions differ by " + std::to_string(gltf_error));

  // The clip checker on the BVH.
  auto report = geomocap::check::CheckClipFile(bvh);
  if (!report.ok()) return Fail(report.status().message());
  if (report.value().frames != clip.num_frames() || report.value().non_finite != 0 ||
      report.value().joint_names.size() != back.skeleton.joints.size()) {
    return Fail("clip check: " + geomocap::check::FormatClipCheckText(report.value()));
  }
  std::printf("consumer: OK (%d joints, %d in the BVH, %d in the GLB, %d frames)\n", skeleton.num_joints(),
              back.skeleton.num_joints(), gback.skeleton.num_joints(), clip.num_frames());
  return 0;
}
