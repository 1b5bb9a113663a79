// The Bayesian tracker (thesis Chapter 3) per frame against the extraction stage measured in the
// same run, on the bundled sample sequence scaled to 320x240 and 640x480:
//   baseline_extraction   mask -> candidates (every maximum, the tracker's input)
//   tracker               prior maps + tracking + detection (label::BayesTracker::Step)
//   measures              rasterised silhouette, torso axis and head height limit (the
//                         pipeline's cells; measures_exact: every pixel)
//   pipeline              mask -> track (all of the above, one thread); frames/s printed
//
//   build/bench/track_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <cstdio>
#include <string>
#include <vector>

#include "bench_frames.h"
#include "bench_report.h"
#include "geomocap/features/extractor.h"
#include "geomocap/features/torso.h"
#include "geomocap/label/bayes.h"
#include "geomocap/pipeline/track_labeller.h"

namespace geomocap::bench {
namespace {

const cv::Size kSizes[] = {{320, 240}, {640, 480}};
std::string SizeName(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

void Extraction(benchmark::State& state, const std::vector<cv::Mat>* frames) {
  features::Extractor extractor(features::ExtractionOptions{});
  features::Candidates c;
  size_t i = 0;
  for (auto _ : state) {
    if (!extractor.Run((*frames)[i++ % frames->size()], &c).ok()) state.SkipWithError("extraction failed");
    benchmark::DoNotOptimize(c.maxima.data());
  }
}

// The observations of the whole sequence, prepared outside the timed loops.
std::vector<label::BayesObservation> Observations(const std::vector<cv::Mat>& frames) {
  pipeline::TrackLabeller labeller{pipeline::TrackLabelOptions{}};
  std::vector<label::BayesObservation> out;
  label::TrackedFrame f;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!labeller.Run(frames[i], static_cast<int>(i), &f).ok()) return {};
    out.push_back(labeller.observation());
  }
  return out;
}

void Tracker(benchmark::State& state, const std::vector<cv::Mat>* frames) {
  const auto observations = Observations(*frames);
  if (observations.empty()) state.SkipWithError("no observation");
  label::BayesTracker tracker{label::TrackerOptions{}};
  label::TrackedFrame f;
  size_t i = 0;
  for (auto _ : state) {
    // In sequence order, restarting at the end, as a real run would see the frames.
    if (i % observations.size() == 0) tracker.Reset();
    tracker.Step(observations[i++ % observations.size()], &f);
    benchmark::DoNotOptimize(f.labels.data());
  }
}

// `cell_px`: 0 = the tracking pipeline's default cells, 1 = every pixel (the intra route's).
void Measures(benchmark::State& state, const std::vector<cv::Mat>* frames, int cell_px) {
  features::TorsoOptions options = pipeline::TrackLabelOptions{}.torso;
  if (cell_px > 0) options.cell_px = cell_px;
  features::Extractor extractor(features::ExtractionOptions{});
  std::vector<features::Candidates> prepared(frames->size());
  for (size_t k = 0; k < frames->size(); ++k) {
    if (!extractor.Run((*frames)[k], &prepared[k]).ok()) state.SkipWithError("extraction failed");
  }
  features::TorsoContext context;
  cv::Mat silhouette;
  size_t i = 0;
  for (auto _ : state) {
    const features::Candidates& c = prepared[i++ % prepared.size()];
    features::Rasterize(c.silhouette, &silhouette);
    const cv::Rect box = c.silhouette.bounding_box;
    const features::TorsoAxis axis =
        features::ComputeTorsoAxis(silhouette, box, static_cast<double>(box.height), options, &context);
    const SilhouetteMeasures m = pipeline::MeasureSilhouette(c, axis);
    benchmark::DoNotOptimize(m.head_limit_y);
  }
}

void Pipeline(benchmark::State& state, const std::vector<cv::Mat>* frames) {
  pipeline::TrackLabeller labeller{pipeline::TrackLabelOptions{}};
  label::TrackedFrame f;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % frames->size();
    if (!labeller.Run((*frames)[k], static_cast<int>(k), &f).ok()) state.SkipWithError("track failed");
    benchmark::DoNotOptimize(f.labels.data());
  }
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  std::vector<std::vector<cv::Mat>> storage;
  storage.reserve(std::size(kSizes));
  const char* stages[] = {"baseline_extraction", "tracker", "measures", "measures_exact", "pipeline"};
  for (cv::Size s : kSizes) {
    storage.push_back(SampleMaskFrames(s));
    const std::vector<cv::Mat>* frames = &storage.back();
    benchmark::RegisterBenchmark(("baseline_extraction/" + SizeName(s)).c_str(), Extraction, frames);
    benchmark::RegisterBenchmark(("tracker/" + SizeName(s)).c_str(), Tracker, frames);
    benchmark::RegisterBenchmark(("measures/" + SizeName(s)).c_str(), Measures, frames, 0);
    benchmark::RegisterBenchmark(("measures_exact/" + SizeName(s)).c_str(), Measures, frames, 1);
    benchmark::RegisterBenchmark(("pipeline/" + SizeName(s)).c_str(), Pipeline, frames);
  }
  const Medians m = RunAll(argc, argv);
  if (m.empty()) return 0;
  std::printf("\nPer frame, median of repetitions; ratio = stage / extraction (same run)\n");
  std::printf("%-24s %10s %12s %8s %12s\n", "stage", "size", "us/frame", "ratio", "frames/s");
  for (cv::Size s : kSizes) {
    const auto base = m.find("baseline_extraction/" + SizeName(s));
    if (base == m.end()) continue;
    for (const char* which : stages) {
      const auto it = m.find(std::string(which) + "/" + SizeName(s));
      if (it == m.end()) continue;
      std::printf("%-24s %10s %12.2f %7.3fx %12.0f\n", which, SizeName(s).c_str(), it->second / 1e3, it->second / base->second,
                  1e9 / it->second);
    }
  }
  return 0;
}
