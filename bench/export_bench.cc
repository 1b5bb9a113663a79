// Export speed: a 10,000-frame clip of the vitruvian rig (1.75 m, a smooth motion within its
// limits) formatted as BVH, against forward kinematics of the same clip in the same run (every
// joint's world transform, every frame: the least any exporter that checks its output does).
//
//   baseline_fk   rig::ComputeWorldTransforms over the 10,000 frames
//   bvh_format    exporters::FormatBvh (decomposition with continuity, numbers) of the clip
//                 (target: under 0.5 s)
//
//   build/bench/export_bench [--benchmark_repetitions=N]
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "bench_report.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::bench {
namespace {

constexpr int kFrames = 10000;

struct Data {
  rig::Clip clip;
  rig::BoneMap map;
};

bool MakeData(Data* d) {
  auto rig = rig::LoadRigJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/vitruvian.json");
  auto map = rig::LoadBoneMapJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/maps/vitruvian.json");
  if (!rig.ok() || !map.ok()) return false;
  d->map = *map;
  d->clip.skeleton = rig->skeleton;
  for (rig::Joint& j : d->clip.skeleton.joints) j.rest_offset *= 1.75;
  for (int f = 0; f < kFrames; ++f) {
    rig::Pose pose = rig::RestPose(d->clip.skeleton);
    pose.root_translation = Eigen::Vector3d(0.2 * std::sin(0.01 * f), 0.93, 0.01 * f);
    for (size_t j = 0; j < pose.local_rotations.size(); ++j) {
      Eigen::Vector3d e;
      for (int k = 0; k < 3; ++k) {
        const double lo = rig->limits[j].min_deg[k], hi = rig->limits[j].max_deg[k];
        e[k] = ((lo + hi) / 2 + 0.4 * (hi - lo) * std::sin(0.05 * f + static_cast<double>(j) + k)) * std::numbers::pi / 180;
      }
      pose.local_rotations[j] = rig::EulerToQuaternion(e, d->clip.skeleton.joints[j].rotation_order);
    }
    d->clip.poses.push_back(pose);
  }
  return true;
}

void BaselineFk(benchmark::State& state, const Data* d) {
  std::vector<Eigen::Isometry3d> world(d->clip.skeleton.joints.size());
  for (auto _ : state) {
    for (const rig::Pose& p : d->clip.poses) rig::ComputeWorldTransforms(d->clip.skeleton, p, world);
    benchmark::DoNotOptimize(world.data());
  }
}

void BvhFormat(benchmark::State& state, const Data* d) {
  exporters::BvhExportOptions o;
  o.map = &d->map;
  size_t bytes = 0;
  for (auto _ : state) {
    auto text = exporters::FormatBvh(d->clip, o);
    if (!text.ok()) state.SkipWithError("format failed");
    bytes = text->size();
    benchmark::DoNotOptimize(text->data());
  }
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}

void GlbFormat(benchmark::State& state, const Data* d, double tolerance_deg) {
  exporters::GltfExportOptions o;
  o.map = &d->map;
  o.rotation_tolerance_deg = tolerance_deg;
  o.translation_tolerance_m = tolerance_deg > 0 ? 0.001 : 0;
  size_t bytes = 0;
  long keys = 0;
  for (auto _ : state) {
    auto file = exporters::FormatGltf(d->clip, o, exporters::GltfContainer::kGlb);
    if (!file.ok()) {
      state.SkipWithError("format failed");
      break;
    }
    bytes = file->main.size();
    keys = file->keys;
    benchmark::DoNotOptimize(file->main.data());
  }
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["keys"] = static_cast<double>(keys);
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  Data d;
  if (!MakeData(&d)) {
    std::fprintf(stderr, "export_bench: could not load rigs/vitruvian.json or its bone map\n");
    return 1;
  }
  benchmark::RegisterBenchmark("baseline_fk", BaselineFk, &d)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("bvh_format", BvhFormat, &d)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("glb_format", GlbFormat, &d, 0.0)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("glb_reduced", GlbFormat, &d, 0.5)->Unit(benchmark::kMillisecond);
  const Medians m = RunAll(argc, argv);
  if (m.empty()) return 0;
  const auto base = m.find("baseline_fk");
  if (base == m.end()) return 0;
  std::printf("\nMedian of repetitions, %d frames; ratio = stage / forward kinematics of the clip (same run)\n", kFrames);
  std::printf("%-14s %12s %10s\n", "stage", "ms/clip", "ratio");
  for (const char* which : {"baseline_fk", "bvh_format", "glb_format", "glb_reduced"}) {
    const auto it = m.find(which);
    if (it == m.end()) continue;
    std::printf("%-14s %12.1f %9.2fx\n", which, it->second / 1e6, it->second / base->second);
  }
  return 0;
}
