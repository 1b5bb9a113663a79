// Intra-image labelling per frame (thesis 2.4) against the extraction stage measured in the same
// run: skeleton (hole filling + homotopic thinning), selective pruning, geodesic skeleton maps,
// the torso axis and the classification, at 320x240 and 640x480.
//
//   build/bench/label_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "bench_frames.h"
#include "bench_report.h"
#include "geomocap/features/extractor.h"
#include "geomocap/features/skeleton.h"
#include "geomocap/label/intra.h"

namespace geomocap::bench {
namespace {

const cv::Size kSizes[] = {{320, 240}, {640, 480}};
std::string SizeName(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

std::vector<cv::Mat> Frames(cv::Size size) { return FigureFrames(size); }

features::ExtractionOptions Intra() {
  features::ExtractionOptions o;
  o.mode = features::ExtractionMode::kIntra;
  return o;
}

// The baseline: extraction in intra mode, the stage the labeller consumes.
void Extraction(benchmark::State& state, const std::vector<cv::Mat>* frames) {
  features::Extractor extractor(Intra());
  features::Candidates c;
  size_t i = 0;
  for (auto _ : state) {
    if (!extractor.Run((*frames)[i++ % frames->size()], &c).ok()) state.SkipWithError("extraction failed");
    benchmark::DoNotOptimize(c.maxima.data());
  }
}

// Skeleton + pruning + maps + torso + classification on extraction outputs prepared outside the loop.
void Labelling(benchmark::State& state, const std::vector<cv::Mat>* frames) {
  features::Extractor extractor(Intra());
  std::vector<features::Candidates> prepared(frames->size());
  for (size_t k = 0; k < frames->size(); ++k) {
    if (!extractor.Run((*frames)[k], &prepared[k]).ok()) state.SkipWithError("extraction failed");
  }
  features::SkeletonAnalyzer analyzer{features::SkeletonOptions{}};
  features::SkeletonResult result;
  IntraFeatures f;
  label::LabelledFrame out;
  size_t i = 0;
  for (auto _ : state) {
    analyzer.Run(prepared[i++ % prepared.size()], 0, &result, &f);
    label::LabelIntra(f, label::IntraOptions{}, &out);
    benchmark::DoNotOptimize(out.labels.data());
  }
}

void Thinning(benchmark::State& state, const std::vector<cv::Mat>* frames) {
  features::ThinningContext ctx;
  cv::Mat skeleton;
  size_t i = 0;
  for (auto _ : state) {
    features::ThinHomotopic((*frames)[i++ % frames->size()], &skeleton, &ctx);
    benchmark::DoNotOptimize(skeleton.data);
  }
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  std::vector<std::vector<cv::Mat>> storage;
  storage.reserve(std::size(kSizes));
  for (cv::Size s : kSizes) {
    storage.push_back(Frames(s));
    const std::vector<cv::Mat>* frames = &storage.back();
    benchmark::RegisterBenchmark(("baseline_extraction/" + SizeName(s)).c_str(), Extraction, frames);
    benchmark::RegisterBenchmark(("label_intra/" + SizeName(s)).c_str(), Labelling, frames);
    benchmark::RegisterBenchmark(("thinning_full_image/" + SizeName(s)).c_str(), Thinning, frames);
  }
  const Medians m = RunAll(argc, argv);
  if (m.empty()) return 0;
  std::printf("\nPer frame, median of repetitions; ratio = stage / intra extraction (same run)\n");
  std::printf("%-48s %10s %12s %8s\n", "stage", "size", "us/frame", "ratio");
  for (cv::Size s : kSizes) {
    const auto base = m.find("baseline_extraction/" + SizeName(s));
    if (base == m.end()) continue;
    for (const char* which : {"baseline_extraction", "label_intra", "thinning_full_image"}) {
      const auto it = m.find(std::string(which) + "/" + SizeName(s));
      if (it == m.end()) continue;
      std::printf("%-48s %10s %12.1f %7.2fx\n", which, SizeName(s).c_str(), it->second / 1e3, it->second / base->second);
    }
  }
  return 0;
}
