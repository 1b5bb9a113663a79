// Synthetic mask rendering per frame against a baseline measured in the same run: PNG-encoding
// the same 640x480 mask (cv::imencode, default compression), a cost every writer of a sequence
// pays anyway. Prints the time per frame of building + projecting + rasterising the body, of the
// full ground truth (regions and the five leave-one-limb-out renders), their ratio to the
// baseline and frames per second (target: >= 200 masks/s at 640x480 on one core).
//
//   build/bench/synth_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <cstdio>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bench_report.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/synth/motions.h"
#include "geomocap/synth/render.h"

namespace geomocap::bench {
namespace {

struct Scene {
  std::vector<std::vector<synth::Primitive>> bodies;
  synth::ViewRig rig;
  cv::Size size;
};

Scene MakeScene(cv::Size size, synth::Projection projection) {
  Scene scene;
  scene.size = size;
  auto rig = rig::LoadRigJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/vitruvian.json");
  auto map = rig::LoadBoneMapJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/maps/vitruvian.json");
  if (!rig.ok() || !map.ok()) return scene;
  synth::MotionOptions mo;
  mo.num_frames = 60;
  auto clip = synth::MakeProceduralMotion("dodge", *rig, mo);
  if (!clip.ok()) return scene;
  synth::PrepareOptions po;
  po.facing = synth::Facing::kFileAxes;
  auto motion = synth::PrepareMotion(*clip, *map, po);
  if (!motion.ok()) return scene;
  synth::SubjectContext ctx;
  synth::SubjectFrame f;
  for (int k = 0; k < clip->num_frames(); ++k) {
    synth::SubjectAt(*motion, k * clip->frame_time_s, &ctx, &f);
    scene.bodies.emplace_back();
    synth::BuildBody(f.roles, {}, &scene.bodies.back());
  }
  synth::CameraOptions cam;
  cam.image_size = size;
  cam.projection = projection;
  scene.rig = synth::FrameView(cam, {}, 1.75, scene.bodies);
  return scene;
}

void Baseline(benchmark::State& state, const Scene* scene) {
  std::vector<synth::Primitive2D> p;
  std::vector<cv::Mat> masks;
  const int n = static_cast<int>(scene->bodies.size());
  for (int k = 0; k < n; ++k) {
    synth::ProjectBody(scene->bodies[static_cast<size_t>(k)], synth::CameraAt(scene->rig, k, n), &p);
    masks.emplace_back();
    synth::RasteriseMask(p, scene->size, 0, &masks.back());
  }
  std::vector<uchar> png;
  size_t i = 0;
  for (auto _ : state) {
    cv::imencode(".png", masks[i++ % masks.size()], png);
    benchmark::DoNotOptimize(png.data());
  }
}

void Mask(benchmark::State& state, const Scene* scene) {
  std::vector<synth::Primitive2D> p;
  cv::Mat mask;
  const int n = static_cast<int>(scene->bodies.size());
  int k = 0;
  for (auto _ : state) {
    synth::ProjectBody(scene->bodies[static_cast<size_t>(k)], synth::CameraAt(scene->rig, k, n), &p);
    synth::RasteriseMask(p, scene->size, 0, &mask);
    benchmark::DoNotOptimize(mask.data);
    k = (k + 1) % n;
  }
}

void Truth(benchmark::State& state, const Scene* scene) {
  std::vector<synth::Primitive2D> p;
  cv::Mat mask, regions;
  synth::TruthContext ctx;
  synth::FrameTruth truth;
  const int n = static_cast<int>(scene->bodies.size());
  int k = 0;
  for (auto _ : state) {
    synth::ProjectBody(scene->bodies[static_cast<size_t>(k)], synth::CameraAt(scene->rig, k, n), &p);
    synth::RasteriseMask(p, scene->size, 0, &mask);
    synth::ComputeRegionsAndVisibility(p, mask, 0.03 * scene->size.height, &ctx, &regions, &truth);
    benchmark::DoNotOptimize(regions.data);
    k = (k + 1) % n;
  }
}

void PrintTables(const Medians& m) {
  std::printf("\n%-34s %12s %10s %10s\n", "stage (640x480, one core)", "us/frame", "x png", "frames/s");
  const auto base = m.find("baseline_png_encode/640x480");
  bool ok = true;
  for (const char* name : {"baseline_png_encode/640x480", "mask/pinhole/640x480", "mask/orthographic/640x480",
                           "mask_and_truth/pinhole/640x480"}) {
    const auto it = m.find(name);
    if (it == m.end()) continue;
    const double ratio = base != m.end() ? it->second / base->second : 0.0;
    std::printf("%-34s %12.1f %10.3f %10.0f\n", name, it->second / 1e3, ratio, 1e9 / it->second);
  }
  const auto mask = m.find("mask/pinhole/640x480");
  if (mask != m.end()) {
    const double fps = 1e9 / mask->second;
    std::printf("\nmask rendering at 640x480: %.0f frames/s on one core (target >= 200): %s\n", fps,
                fps >= 200 ? "ok" : "FAIL");
    ok &= fps >= 200;
  }
  std::printf("targets: %s\n", ok ? "all met" : "NOT MET");
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  cv::setNumThreads(1);
  static const Scene pinhole = MakeScene({640, 480}, geomocap::synth::Projection::kPinhole);
  static const Scene ortho = MakeScene({640, 480}, geomocap::synth::Projection::kOrthographic);
  if (pinhole.bodies.empty()) {
    std::fprintf(stderr, "synth_bench: cannot load rigs/vitruvian.json\n");
    return 1;
  }
  benchmark::RegisterBenchmark("baseline_png_encode/640x480", Baseline, &pinhole)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("mask/pinhole/640x480", Mask, &pinhole)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("mask/orthographic/640x480", Mask, &ortho)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("mask_and_truth/pinhole/640x480", Truth, &pinhole)->Unit(benchmark::kMicrosecond);
  const Medians medians = RunAll(argc, argv);
  if (!medians.empty()) PrintTables(medians);
  return 0;
}
