// Crucial-point extraction per frame against a baseline measured in the same run:
// cv::connectedComponents (8-connected) + cv::findContours (external, every pixel) on the same
// masks, the least any silhouette pipeline does. Prints, per image size, the time per frame of
// each geodesic algorithm and of the whole extraction, their ratio to the baseline, frames per
// second and nanoseconds per pixel (flat across sizes = linear cost).
//
//   build/bench/features_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_frames.h"
#include "bench_report.h"
#include "geomocap/features/extractor.h"

namespace geomocap::bench {
namespace {

using features::GeodesicMethod;
using features::GridMetric;

const cv::Size kSizes[] = {{320, 240}, {640, 480}, {1280, 720}};

std::string SizeName(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

// The bundled sample masks scaled to `size`, and the capsule figure drawn natively in eight
// poses at that size.
std::vector<cv::Mat> Frames(cv::Size size) {
  std::vector<cv::Mat> frames = SampleMaskFrames(size);
  for (cv::Mat& m : FigureFrames(size)) frames.push_back(m);
  return frames;
}

// Worst case for run-based work: salt-and-pepper masks where runs and components number in
// the tens of thousands, so every stage pays per pixel. Shows the bound is linear.
std::vector<cv::Mat> NoiseFrames(cv::Size size) {
  std::vector<cv::Mat> frames;
  cv::RNG rng(12345);
  for (int i = 0; i < 4; ++i) {
    cv::Mat noise(size, CV_8UC1), mask;
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::compare(noise, 128, mask, cv::CMP_GT);
    frames.push_back(mask);
  }
  return frames;
}

void Baseline(benchmark::State& state, const std::vector<cv::Mat>* frames) {
  cv::Mat labels;
  std::vector<std::vector<cv::Point>> contours;
  size_t i = 0;
  for (auto _ : state) {
    const cv::Mat& m = (*frames)[i++ % frames->size()];
    const int n = cv::connectedComponents(m, labels, 8, CV_32S);
    cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    benchmark::DoNotOptimize(n);
    benchmark::DoNotOptimize(contours.data());
  }
}

features::ExtractionOptions Options(GeodesicMethod method, GridMetric metric) {
  features::ExtractionOptions o;
  o.geodesic.method = method;
  o.geodesic.metric = metric;
  return o;
}

void Extract(benchmark::State& state, const std::vector<cv::Mat>* frames, features::ExtractionOptions options) {
  features::Extractor extractor(options);
  features::Candidates c;
  size_t i = 0;
  for (auto _ : state) {
    if (!extractor.Run((*frames)[i++ % frames->size()], &c).ok()) state.SkipWithError("extraction failed");
    benchmark::DoNotOptimize(c.maxima.data());
  }
}

// The distance step alone, on silhouettes and seeds prepared outside the timed loop.
struct Prepared {
  std::vector<features::RunSilhouette> silhouettes;
  std::vector<cv::Point> seeds;
};

Prepared Prepare(const std::vector<cv::Mat>& frames) {
  Prepared p;
  features::SilhouetteContext ctx;
  for (const cv::Mat& m : frames) {
    p.silhouettes.emplace_back();
    features::ExtractLargestComponent(m, &ctx, &p.silhouettes.back());
    p.seeds.push_back(features::ComputeCentreOfGravity(p.silhouettes.back()).seed);
  }
  return p;
}

void Geodesic(benchmark::State& state, const Prepared* p, features::GeodesicOptions options) {
  features::GeodesicContext ctx;
  cv::Mat map;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % p->silhouettes.size();
    if (options.method == GeodesicMethod::kSlices) {
      const auto d = features::ComputeSliceDistances(p->silhouettes[k], p->seeds[k], &ctx);
      benchmark::DoNotOptimize(d.key_distance);
    } else {
      features::ComputeGeodesicMap(p->silhouettes[k], p->seeds[k], options, &ctx, &map);
      benchmark::DoNotOptimize(map.data);
    }
  }
}

struct Row {
  const char* label;
  std::string prefix;
  double limit;  // ratio target, 0 = none
};

void PrintTables(const Medians& m) {
  const Row rows[] = {
      {"extraction, slices (default)", "extract/slices", 2.0},
      {"extraction, exact 4-connected", "extract/exact4", 4.0},
      {"extraction, exact chamfer 3-4", "extract/chamfer", 0},
      {"extraction, morphological 3x3", "extract/morph_square3", 0},
      {"geodesic only, slices", "geodesic/slices", 0},
      {"geodesic only, exact 4-connected", "geodesic/exact4", 0},
      {"geodesic only, morphological 3x3", "geodesic/morph_square3", 0},
  };
  std::printf("\nPer frame, median of repetitions; ratio = stage / baseline (connectedComponents + findContours)\n");
  std::printf("%-34s %10s %12s %10s %10s %8s %8s\n", "stage", "size", "us/frame", "frames/s", "ns/pixel", "ratio",
              "target");
  bool all_ok = true;
  for (const Row& row : rows) {
    for (cv::Size s : kSizes) {
      const std::string size = SizeName(s);
      const auto it = m.find(row.prefix + "/" + size);
      const auto base = m.find("baseline/" + size);
      if (it == m.end() || base == m.end()) continue;
      const double ns = it->second;
      const double ratio = ns / base->second;
      const double pixels = static_cast<double>(s.area());
      char target[16] = "";
      if (row.limit > 0) {
        const bool ok = ratio <= row.limit;
        all_ok &= ok;
        std::snprintf(target, sizeof target, "%s%.0fx", ok ? "<=" : "FAIL>", row.limit);
      }
      std::printf("%-34s %10s %12.1f %10.0f %10.3f %7.2fx %8s\n", row.label, size.c_str(), ns / 1e3, 1e9 / ns,
                  ns / pixels, ratio, target);
    }
  }
  for (const char* which : {"baseline", "noise/baseline", "noise/extract_slices"}) {
    for (cv::Size s : kSizes) {
      const auto it = m.find(std::string(which) + "/" + SizeName(s));
      const auto base = m.find(std::string(which).rfind("noise/", 0) == 0 ? "noise/baseline/" + SizeName(s)
                                                                          : "baseline/" + SizeName(s));
      if (it == m.end() || base == m.end()) continue;
      std::printf("%-34s %10s %12.1f %10.0f %10.3f %7.2fx\n", which, SizeName(s).c_str(), it->second / 1e3,
                  1e9 / it->second, it->second / static_cast<double>(s.area()), it->second / base->second);
    }
  }
  // Time per frame against pixel count: linear cost keeps ns/pixel flat; below-linear growth
  // means the cost follows runs and contour length, which grow like the image's side.
  const auto small = m.find("extract/slices/320x240"), large = m.find("extract/slices/1280x720");
  if (small != m.end() && large != m.end()) {
    std::printf("\nslices extraction, 1280x720 vs 320x240: %.1fx the pixels, %.2fx the time per frame\n",
                1280.0 * 720 / (320.0 * 240), large->second / small->second);
  }
  const auto nsmall = m.find("noise/extract_slices/320x240"), nlarge = m.find("noise/extract_slices/1280x720");
  if (nsmall != m.end() && nlarge != m.end()) {
    std::printf("worst case (noise masks), 1280x720 vs 320x240: %.1fx the pixels, %.2fx the time per frame\n",
                1280.0 * 720 / (320.0 * 240), nlarge->second / nsmall->second);
  }
  const auto slices320 = m.find("extract/slices/320x240");
  if (slices320 != m.end()) {
    const double fps = 1e9 / slices320->second;
    std::printf("\nslices extraction at 320x240: %.0f frames/s on one core (target >= 3000): %s\n", fps,
                fps >= 3000 ? "ok" : "FAIL");
    all_ok &= fps >= 3000;
  }
  std::printf("targets: %s\n", all_ok ? "all met" : "NOT MET");
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  // One core: OpenCV would otherwise spread the baseline's labelling over threads.
  cv::setNumThreads(1);
  static std::vector<std::vector<cv::Mat>> frames;
  static std::vector<Prepared> prepared;
  static std::vector<std::vector<cv::Mat>> noise;
  frames.reserve(std::size(kSizes));
  noise.reserve(std::size(kSizes));
  prepared.reserve(std::size(kSizes));
  for (cv::Size s : kSizes) {
    frames.push_back(Frames(s));
    prepared.push_back(Prepare(frames.back()));
    const std::string size = SizeName(s);
    const auto* f = &frames.back();
    const auto* p = &prepared.back();
    noise.push_back(NoiseFrames(s));
    benchmark::RegisterBenchmark(("noise/baseline/" + size).c_str(), Baseline, &noise.back())->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("noise/extract_slices/" + size).c_str(), Extract, &noise.back(),
                                 Options(GeodesicMethod::kSlices, GridMetric::k4))->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("baseline/" + size).c_str(), Baseline, f)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("extract/slices/" + size).c_str(), Extract, f,
                                 Options(GeodesicMethod::kSlices, GridMetric::k4))->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("extract/exact4/" + size).c_str(), Extract, f,
                                 Options(GeodesicMethod::kExact, GridMetric::k4))->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("extract/chamfer/" + size).c_str(), Extract, f,
                                 Options(GeodesicMethod::kExact, GridMetric::kChamfer34))->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("extract/morph_square3/" + size).c_str(), Extract, f,
                                 Options(GeodesicMethod::kMorphological, GridMetric::k4))->Unit(benchmark::kMicrosecond);
    geomocap::features::GeodesicOptions slices, exact4, morph;
    exact4.method = GeodesicMethod::kExact;
    morph.method = GeodesicMethod::kMorphological;
    benchmark::RegisterBenchmark(("geodesic/slices/" + size).c_str(), Geodesic, p, slices)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("geodesic/exact4/" + size).c_str(), Geodesic, p, exact4)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("geodesic/morph_square3/" + size).c_str(), Geodesic, p, morph)->Unit(benchmark::kMicrosecond);
  }
  const Medians medians = RunAll(argc, argv);
  if (!medians.empty()) PrintTables(medians);
  return 0;
}
