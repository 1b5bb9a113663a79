// Writes the glTF files the outside readers check (the Khronos validator, three.js, Blender),
// each with the clip's forward kinematics beside it:
//
//   gltf_samples OUT_DIR
//
// OUT_DIR/manifest.tsv lists "file<TAB>positions csv<TAB>tolerance m" per file; each CSV is
// "frame,time_s,node,x,y,z": every joint's and End Site's world position (the node named as in
// the file) at every frame, from the clip itself, metres. The tolerance is what the file may miss it by:
// float storage, plus the key-reduction bound for the reduced file.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"
#include "test_clips.h"

namespace gm = geomocap;
namespace ex = geomocap::exporters;

namespace {

std::string Positions(const gm::rig::Clip& clip, const std::vector<std::string>& names) {
  std::string csv = "frame,time_s,node,x,y,z\n";
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  char line[256];
  for (int f = 0; f < clip.num_frames(); ++f) {
    gm::rig::ComputeWorldTransforms(clip.skeleton, clip.poses[static_cast<size_t>(f)], world);
    auto row = [&](const std::string& node, const Eigen::Vector3d& p) {
      std::snprintf(line, sizeof line, "%d,%.9f,%s,%.7f,%.7f,%.7f\n", f, f * clip.frame_time_s, node.c_str(), p.x(), p.y(), p.z());
      csv += line;
    };
    for (size_t j = 0; j < world.size(); ++j) row(names[j], world[j].translation());
    // End Sites are leaf nodes "<joint>_End" (gltf_writer.h).
    for (size_t j = 0; j < world.size(); ++j) {
      if (clip.skeleton.joints[j].end_site) row(names[j] + "_End", world[j] * *clip.skeleton.joints[j].end_site);
    }
  }
  return csv;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: gltf_samples OUT_DIR\n";
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::cerr << out.string() << ": " << ec.message() << "\n";
    return 1;
  }
  std::ofstream manifest(out / "manifest.tsv");
  int failures = 0;
  auto write = [&](const std::string& name, const gm::rig::Clip& clip, const ex::GltfExportOptions& options, double tolerance) {
    const std::filesystem::path file = out / name;
    ex::GltfFile stats;
    if (gm::Status s = ex::WriteGltf(file, clip, options, &stats); !s.ok()) {
      std::cerr << name << ": " << s.message() << "\n";
      ++failures;
      return;
    }
    const std::string csv = file.stem().string() + ".positions.csv";
    std::ofstream(out / csv) << Positions(clip, ex::ExportJointNames(clip.skeleton, options.names, options.map, true));
    manifest << name << '\t' << csv << '\t' << tolerance << '\n';
    std::cout << name << ": " << std::filesystem::file_size(file) << " bytes, " << stats.keys << " keys (" << stats.keys_every_frame
              << " unreduced)\n";
  };

  const gm::rig::RigDefinition rig = ex::test_clips::Vitruvian();
  const gm::rig::BoneMap map = ex::test_clips::VitruvianMap();
  gm::rig::Clip motion = ex::test_clips::Motion(rig, 150, 7);
  motion.confidence.resize(static_cast<size_t>(motion.num_frames() * motion.skeleton.num_joints()));
  for (size_t i = 0; i < motion.confidence.size(); ++i) motion.confidence[i] = (i % 7 == 0) ? 0.5f : (i % 11 == 0 ? 0.2f : 1.0f);
  ex::GltfExportOptions o;
  o.map = &map;
  // Float storage of 1-2 m coordinates through a chain of ~8 joints: a few micrometres.
  constexpr double kFloat = 2e-5;
  write("vitruvian_motion.glb", motion, o, kFloat);
  write("vitruvian_motion.gltf", motion, o, kFloat);
  ex::GltfExportOptions reduced = o;
  reduced.rotation_tolerance_deg = 0.5;
  reduced.translation_tolerance_m = 0.002;
  // 0.5 degree per joint along a chain of ~8 joints of ~0.3 m: a few centimetres at the tips.
  write("vitruvian_reduced.glb", motion, reduced, 0.05);
  ex::GltfExportOptions bare = o;
  bare.body_mesh = false;
  bare.names = ex::BoneNames::kRig;
  write("vitruvian_bones_only.glb", motion, bare, kFloat);

  // Real mocap (CMU 131_01, six frames, committed) and per-joint translations, in metres.
  for (const char* name : {"cmu_131_01_first6", "six_channels"}) {
    auto bvh = gm::rig::ReadBvh(gm::test::SourceDir() / "tests/data/bvh" / (std::string(name) + ".bvh"));
    if (!bvh.ok()) {
      std::cerr << name << ": " << bvh.status().message() << "\n";
      ++failures;
      continue;
    }
    // In metres: CMU's unit is about 5.6 cm, the six-channel excerpt's a centimetre.
    ex::test_clips::Scale(&bvh->clip, std::string(name) == "six_channels" ? 0.01 : 0.056444);
    ex::GltfExportOptions plain;
    plain.names = ex::BoneNames::kRig;
    write(std::string(name) + ".glb", bvh->clip, plain, kFloat);
  }
  return failures == 0 ? 0 : 1;
}
