#include "test_clips.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"

namespace geomocap::exporters::test_clips {

rig::RigDefinition Vitruvian() {
  auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
  EXPECT_TRUE(rig.ok());
  for (rig::Joint& j : rig->skeleton.joints) j.rest_offset *= 1.75;
  return *rig;
}

rig::BoneMap VitruvianMap() {
  auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
  EXPECT_TRUE(map.ok());
  return *map;
}

rig::Clip Motion(const rig::RigDefinition& rig, int frames, unsigned seed) {
  constexpr double kPi = std::numbers::pi;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> phase(rig.skeleton.joints.size());
  for (auto& p : phase) p = Eigen::Vector3d(u(rng), u(rng), u(rng)) * kPi;
  rig::Clip clip;
  clip.skeleton = rig.skeleton;
  clip.frame_time_s = 1.0 / 30;
  for (int f = 0; f < frames; ++f) {
    rig::Pose pose = rig::RestPose(rig.skeleton);
    pose.root_translation = Eigen::Vector3d(0.1 * std::sin(0.1 * f), 0.93, 0.02 * f);
    for (size_t j = 0; j < rig.skeleton.joints.size(); ++j) {
      Eigen::Vector3d e;
      for (int k = 0; k < 3; ++k) {
        const double lo = rig.limits[j].min_deg[k], hi = rig.limits[j].max_deg[k];
        e[k] = ((lo + hi) / 2 + 0.45 * (hi - lo) * std::sin(0.07 * f + phase[j][k])) * kPi / 180;
      }
      if (j == 0) e = Eigen::Vector3d(0.1 * std::sin(0.05 * f), 0.03 * f, 0);  // the root turns round
      pose.local_rotations[j] = rig::EulerToQuaternion(e, rig.skeleton.joints[j].rotation_order);
    }
    clip.poses.push_back(pose);
  }
  return clip;
}

void Scale(rig::Clip* clip, double factor) {
  for (rig::Joint& j : clip->skeleton.joints) {
    j.rest_offset *= factor;
    if (j.end_site) *j.end_site *= factor;
  }
  for (rig::Pose& p : clip->poses) {
    p.root_translation *= factor;
    for (Eigen::Vector3d& t : p.local_translations) t *= factor;
  }
}

std::vector<std::pair<std::string, Eigen::Vector3d>> ExportedPositions(const ExportSkeleton& skeleton, const rig::Clip& clip,
                                                                        const rig::Pose& pose) {
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  EXPECT_TRUE(rig::ComputeWorldTransforms(clip.skeleton, pose, world));
  std::vector<std::pair<std::string, Eigen::Vector3d>> out;
  for (const ExportJoint& e : skeleton.joints) {
    const Eigen::Vector3d p = e.joint >= 0 ? world[static_cast<size_t>(e.joint)].translation()
                                           : world[static_cast<size_t>(e.parent)] * e.offset;
    out.emplace_back(e.name, p);
  }
  return out;
}

}  // namespace geomocap::exporters::test_clips
