// The reference the outside readers of a capture's files are held to: every joint of a BVH the
// capture wrote, at every frame, as our reader and forward kinematics place it:
//
//   clip_positions IN.bvh OUT.positions.csv
//
// OUT is "frame,time_s,node,x,y,z" (scripts/blender_check.py and tests/js/three_playback.mjs
// read it), in the BVH's own axes and unit: for the blender and three presets that is the GLB's,
// FBX's and Collada's frame too (metres, Y up), so one CSV beside clip.bvh, clip.glb, clip.fbx and
// clip.dae holds every reader of every format to the same positions.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: clip_positions IN.bvh OUT.positions.csv\n";
    return 2;
  }
  auto bvh = geomocap::rig::ReadBvh(argv[1]);
  if (!bvh.ok()) {
    std::cerr << bvh.status().message() << "\n";
    return 1;
  }
  const geomocap::rig::Clip& clip = bvh->clip;
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  std::string csv = "frame,time_s,node,x,y,z\n";
  char line[256];
  for (int f = 0; f < clip.num_frames(); ++f) {
    if (!geomocap::rig::ComputeWorldTransforms(clip.skeleton, clip.poses[static_cast<size_t>(f)], world)) {
      std::cerr << argv[1] << ": frame " << f << ": no forward kinematics\n";
      return 1;
    }
    for (size_t j = 0; j < world.size(); ++j) {
      const Eigen::Vector3d p = world[j].translation();
      std::snprintf(line, sizeof line, "%d,%.9f,%s,%.7f,%.7f,%.7f\n", f, f * clip.frame_time_s, clip.skeleton.joints[j].name.c_str(), p.x(),
                    p.y(), p.z());
      csv += line;
    }
  }
  std::ofstream out(argv[2]);
  out << csv;
  if (!out.flush()) {
    std::cerr << argv[2] << ": cannot write\n";
    return 1;
  }
  return 0;
}
