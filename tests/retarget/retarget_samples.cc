// Writes retargeted avatars for the outside readers (the Khronos validator, three.js), each
// with the retargeted clip's positions beside it:
//
//   retarget_samples OUT_DIR
//
// OUT_DIR/manifest.tsv: "file<TAB>positions csv<TAB>tolerance m<TAB>avatar" per file (the
// avatar is the baseline: its own validator issues are allowed, none added). Always: the
// committed CMU excerpt on our own skinned vitruvian GLB; with ../shared: a CMU walk and a
// Bandai-Namco kick on CesiumMan, RiggedFigure and RobotExpressive, and VRM: a VRM avatar and
// a VRM Animation clip.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/pipeline/retarget_files.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/rig_json.h"
#include "support/test_paths.h"

namespace gm = geomocap;
namespace fs = std::filesystem;

namespace {

// Nodes by index ("#12"): avatars repeat names (RobotExpressive names mesh nodes like bones).
std::string Positions(const gm::rig::Clip& clip, const std::vector<int>& nodes) {
  std::string csv = "frame,time_s,node,x,y,z\n";
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  char line[256];
  for (int f = 0; f < clip.num_frames(); ++f) {
    gm::rig::ComputeWorldTransforms(clip.skeleton, clip.poses[static_cast<size_t>(f)], world);
    for (size_t j = 0; j < world.size(); ++j) {
      const Eigen::Vector3d p = world[j].translation();
      std::snprintf(line, sizeof line, "%d,%.9f,#%d,%.7f,%.7f,%.7f\n", f, f * clip.frame_time_s, nodes[j], p.x(), p.y(), p.z());
      csv += line;
    }
  }
  return csv;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: retarget_samples OUT_DIR\n";
    return 2;
  }
  const fs::path out = argv[1];
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << out.string() << ": " << ec.message() << "\n";
    return 1;
  }
  // Our own avatar: the vitruvian rig's skinned GLB, standing still.
  auto rig = gm::rig::LoadRigJson(gm::test::SourceDir() / "rigs/vitruvian.json");
  auto map = gm::rig::LoadBoneMapJson(gm::test::SourceDir() / "rigs/maps/vitruvian.json");
  if (!rig.ok() || !map.ok()) {
    std::cerr << "rigs/vitruvian.json or its map: unreadable\n";
    return 1;
  }
  gm::rig::Clip still;
  still.skeleton = rig->skeleton;
  for (gm::rig::Joint& j : still.skeleton.joints) j.rest_offset *= 1.75;
  gm::rig::Pose rest = gm::rig::RestPose(still.skeleton);
  still.poses = {rest, rest};
  gm::exporters::GltfExportOptions o;
  o.map = &*map;
  if (gm::Status s = gm::exporters::WriteGltf(out / "vitruvian_avatar.glb", still, o); !s.ok()) {
    std::cerr << s.message() << "\n";
    return 1;
  }

  struct Job {
    fs::path source, avatar;
    std::string name;
  };
  std::vector<Job> jobs = {{gm::test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh", out / "vitruvian_avatar.glb", "cmu_on_vitruvian.glb"}};
  const fs::path shared = gm::test::SharedDataDir();
  if (!shared.empty()) {
    const fs::path walk = shared / "mocap/cmu/cmu_02_01.bvh", kick = shared / "mocap/bandai-namco/dataset-1_kick_normal_001.bvh";
    for (const auto& [avatar, tag] : {std::pair{"khronos/CesiumMan/CesiumMan.glb", "cesiumman"}, {"khronos/RiggedFigure/RiggedFigure.glb", "riggedfigure"},
                                      {"robot-expressive/RobotExpressive.glb", "robot"}}) {
      jobs.push_back({walk, shared / "avatars" / avatar, std::string("cmu_walk_on_") + tag + ".glb"});
      jobs.push_back({kick, shared / "avatars" / avatar, std::string("bandai_kick_on_") + tag + ".glb"});
    }
    // A VRM avatar (a GLB with the VRMC_vrm humanoid, no skin) and a VRM Animation clip.
    const fs::path vrm = shared / "avatars/vrm/VRMC_vrm_expressions_isBinary_Overrides.vrm";
    jobs.push_back({walk, vrm, "cmu_walk_on_vrm.glb"});
    jobs.push_back({shared / "avatars/vrm/three-vrm_test.vrma", vrm, "vrma_on_vrm.glb"});
    jobs.push_back({shared / "avatars/vrm/three-vrm_test.vrma", shared / "avatars/khronos/CesiumMan/CesiumMan.glb", "vrma_on_cesiumman.glb"});
  } else {
    std::printf("../shared/data is absent: only the committed CMU excerpt on our own avatar\n");
  }
  std::ofstream manifest(out / "manifest.tsv");
  int failures = 0;
  for (const Job& job : jobs) {
    auto source = gm::pipeline::LoadCharacterFile(job.source, "auto");
    auto target = gm::pipeline::LoadCharacterFile(job.avatar, "auto");
    gm::rig::Clip clip;
    gm::Status s = !source.ok() ? source.status() : !target.ok() ? target.status() : gm::pipeline::WriteRetargeted(*source, *target, out / job.name, {}, &clip);
    if (!s.ok()) {
      std::cerr << job.name << ": " << s.message() << "\n";
      ++failures;
      continue;
    }
    const std::string csv = fs::path(job.name).stem().string() + ".positions.csv";
    std::ofstream(out / csv) << Positions(clip, target->gltf->joint_nodes);
    manifest << job.name << '\t' << csv << '\t' << 2e-5 << '\t' << fs::absolute(job.avatar).string() << '\n';
    std::printf("%s: %d frames\n", job.name.c_str(), clip.num_frames());
  }
  return failures == 0 ? 0 : 1;
}
