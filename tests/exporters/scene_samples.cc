// Writes the FBX files the outside readers check (three.js's FBXLoader, Blender), and one clip in
// every format (skeleton.bvh, skeleton_three.bvh, .glb, .fbx, .dae: one skeleton,
// export_skeleton.h), each with the clip's forward kinematics beside it:
//
//   scene_samples OUT_DIR
//
// OUT_DIR/manifest.tsv lists "file<TAB>positions csv<TAB>tolerance m" per FBX file; each CSV is
// "frame,time_s,node,x,y,z": every exported joint's world position (export_skeleton.h's joints,
// named as written, End Site leaves included) at every frame, metres, in the clip's axes
// (Y up). The tolerance: float storage of the keys.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "geomocap/exporters/assimp_writer.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/fbx_writer.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/rig/bvh_reader.h"
#include "support/test_paths.h"
#include "test_clips.h"

namespace gm = geomocap;
namespace ex = geomocap::exporters;

namespace {

std::string Positions(const gm::rig::Clip& clip, const ex::ExportSkeleton& skeleton) {
  std::string csv = "frame,time_s,node,x,y,z\n";
  char line[256];
  for (int f = 0; f < clip.num_frames(); ++f) {
    for (const auto& [name, p] : ex::test_clips::ExportedPositions(skeleton, clip, clip.poses[static_cast<size_t>(f)])) {
      std::snprintf(line, sizeof line, "%d,%.9f,%s,%.7f,%.7f,%.7f\n", f, f * clip.frame_time_s, name.c_str(), p.x(), p.y(), p.z());
      csv += line;
    }
  }
  return csv;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: scene_samples OUT_DIR\n";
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
  // Float keys of 1-2 m coordinates (or 100-200 cm) through a chain of ~8 joints.
  constexpr double kFloat = 2e-5;
  auto write_fbx = [&](const std::string& name, const gm::rig::Clip& clip, const ex::FbxExportOptions& options) {
    const std::filesystem::path file = out / name;
    if (gm::Status s = ex::WriteFbx(file, clip, options); !s.ok()) {
      std::cerr << name << ": " << s.message() << "\n";
      ++failures;
      return;
    }
    const std::string csv = file.stem().string() + ".positions.csv";
    std::ofstream(out / csv) << Positions(clip, ex::MakeExportSkeleton(clip.skeleton, options.names, options.map, options.bone_axes));
    manifest << name << '\t' << csv << '\t' << kFloat << '\n';
    std::cout << name << ": " << std::filesystem::file_size(file) << " bytes\n";
  };

  const gm::rig::RigDefinition rig = ex::test_clips::Vitruvian();
  const gm::rig::BoneMap map = ex::test_clips::VitruvianMap();
  const gm::rig::Clip motion = ex::test_clips::Motion(rig, 150, 7);
  ex::FbxExportOptions o;
  o.map = &map;
  write_fbx("vitruvian_motion.fbx", motion, o);  // centimetres
  ex::FbxExportOptions metres = o;
  metres.units_per_metre = 1;
  write_fbx("vitruvian_motion_m.fbx", motion, metres);

  // Real mocap (CMU 131_01, six frames: End Sites as leaf joints) and per-joint translations.
  for (const char* name : {"cmu_131_01_first6", "six_channels"}) {
    auto bvh = gm::rig::ReadBvh(gm::test::SourceDir() / "tests/data/bvh" / (std::string(name) + ".bvh"));
    if (!bvh.ok()) {
      std::cerr << name << ": " << bvh.status().message() << "\n";
      ++failures;
      continue;
    }
    ex::test_clips::Scale(&bvh->clip, std::string(name) == "six_channels" ? 0.01 : 0.056444);
    ex::FbxExportOptions plain;
    plain.names = ex::BoneNames::kRig;
    write_fbx(std::string(name) + ".fbx", bvh->clip, plain);
  }
  // One clip in every format, retarget names, default options (the BVH's the blender preset:
  // metres, Y up, as the others).
  const gm::rig::Clip clip = ex::test_clips::Motion(rig, 60, 3);
  auto check = [&](const std::string& name, const gm::Status& s) {
    if (!s.ok()) {
      std::cerr << name << ": " << s.message() << "\n";
      ++failures;
      return;
    }
    std::ofstream(out / (std::filesystem::path(name).stem().string() + ".positions.csv"))
        << Positions(clip, ex::MakeExportSkeleton(clip.skeleton, ex::BoneNames::kRetarget, &map));
    std::cout << name << ": " << std::filesystem::file_size(out / name) << " bytes\n";
  };
  ex::BvhExportOptions bvh;
  ex::ApplyPreset(*ex::FindTargetPreset("blender"), &bvh);
  bvh.map = &map;
  check("skeleton.bvh", ex::WriteBvh(out / "skeleton.bvh", clip, bvh));
  // The three preset's BVH (the root's OFFSET 0, for BVHLoader, which adds it to the positions).
  ex::BvhExportOptions three = bvh;
  ex::ApplyPreset(*ex::FindTargetPreset("three"), &three);
  check("skeleton_three.bvh", ex::WriteBvh(out / "skeleton_three.bvh", clip, three));
  ex::GltfExportOptions gltf;
  gltf.map = &map;
  check("skeleton.glb", ex::WriteGltf(out / "skeleton.glb", clip, gltf));
  check("skeleton.fbx", ex::WriteFbx(out / "skeleton.fbx", clip, o));
  ex::AssimpExportOptions dae;
  dae.map = &map;
  check("skeleton.dae", ex::WriteAssimpScene(out / "skeleton.dae", clip, dae));
  return failures == 0 ? 0 : 1;
}
