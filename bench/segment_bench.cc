// Segmentation per frame against decoding the same video, measured in the same run: 48 frames of
// the bundled sample figure dressed and lit by the synthetic appearance model (textured room,
// sensor noise), at 640x480 and 320x240, encoded as MJPG (a common camera format).
//   baseline_decode   VideoCapture::read of one frame
//   <method>          Segmenter::Apply on decoded frames (decode excluded)
//   video_to_masks    decode + wht, the whole `video -> masks` path
//
//   build/bench/segment_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "bench_frames.h"
#include "bench_report.h"
#include "geomocap/segment/segmenter.h"
#include "geomocap/synth/appearance.h"

namespace geomocap::bench {
namespace {

namespace fs = std::filesystem;

const cv::Size kSizes[] = {{640, 480}, {320, 240}};
std::string SizeName(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

struct Clip {
  std::vector<cv::Mat> frames;  // BGR
  cv::Mat background;
  fs::path video;
};

Clip MakeClip(cv::Size size) {
  Clip c;
  auto renderer = synth::AppearanceRenderer::Create(size, synth::AppearanceOptions{}, 5);
  if (!renderer.ok()) return c;
  renderer->background().copyTo(c.background);
  c.video = fs::temp_directory_path() / ("geomocap_segment_bench_" + SizeName(size) + ".avi");
  cv::VideoWriter writer(c.video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, size);
  int k = 0;
  for (const cv::Mat& mask : SampleMaskFrames(size)) {
    cv::Mat bgr;
    if (!renderer->Render(mask, nullptr, k++, &bgr).ok()) return Clip{};
    c.frames.push_back(bgr);
    writer.write(bgr);
  }
  return c;
}

// The next frame, rewinding (untimed) at the end of the clip.
void ReadLooping(benchmark::State& state, cv::VideoCapture* cap, cv::Mat* f) {
  if (cap->read(*f)) return;
  state.PauseTiming();
  cap->set(cv::CAP_PROP_POS_FRAMES, 0);
  state.ResumeTiming();
  if (!cap->read(*f)) state.SkipWithError("decode failed");
}

void Decode(benchmark::State& state, const Clip* clip) {
  cv::VideoCapture cap(clip->video.string(), cv::CAP_FFMPEG);
  cv::Mat f;
  for (auto _ : state) {
    ReadLooping(state, &cap, &f);
    benchmark::DoNotOptimize(f.data);
  }
}

void Segment(benchmark::State& state, const Clip* clip, segment::Method method) {
  segment::SegmentOptions o;
  o.method = method;
  segment::Segmenter seg(o);
  if (!seg.SetBackground(clip->background).ok()) state.SkipWithError("background");
  cv::Mat mask;
  segment::FrameReport r;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % clip->frames.size();
    if (!seg.Apply(clip->frames[k], static_cast<int>(k), &mask, &r).ok()) state.SkipWithError("segment failed");
    benchmark::DoNotOptimize(mask.data);
  }
}

void VideoToMasks(benchmark::State& state, const Clip* clip) {
  cv::VideoCapture cap(clip->video.string(), cv::CAP_FFMPEG);
  segment::Segmenter seg{segment::SegmentOptions{}};
  if (!seg.SetBackground(clip->background).ok()) state.SkipWithError("background");
  cv::Mat f, mask;
  segment::FrameReport r;
  int k = 0;
  for (auto _ : state) {
    ReadLooping(state, &cap, &f);
    if (!seg.Apply(f, k++, &mask, &r).ok()) state.SkipWithError("segment failed");
    benchmark::DoNotOptimize(mask.data);
  }
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  using geomocap::segment::Method;
  std::vector<Clip> clips;
  clips.reserve(std::size(kSizes));
  const std::pair<const char*, Method> methods[] = {
      {"wht", Method::kWht}, {"naive", Method::kNaive}, {"mog2", Method::kMog2}, {"knn", Method::kKnn}};
  for (cv::Size s : kSizes) {
    clips.push_back(MakeClip(s));
    const Clip* clip = &clips.back();
    if (clip->frames.empty()) {
      std::fprintf(stderr, "segment_bench: could not prepare the %s clip\n", SizeName(s).c_str());
      return 1;
    }
    benchmark::RegisterBenchmark(("baseline_decode/" + SizeName(s)).c_str(), Decode, clip);
    for (const auto& [name, m] : methods) {
      benchmark::RegisterBenchmark((std::string(name) + "/" + SizeName(s)).c_str(), Segment, clip, m);
    }
    benchmark::RegisterBenchmark(("video_to_masks/" + SizeName(s)).c_str(), VideoToMasks, clip);
  }
  const Medians m = RunAll(argc, argv);
  for (const Clip& c : clips) std::filesystem::remove(c.video);
  if (m.empty()) return 0;
  std::printf("\nPer frame, median of repetitions; ratio = stage / MJPG decode of the same frame (same run)\n");
  std::printf("%-20s %10s %12s %8s %12s\n", "stage", "size", "us/frame", "ratio", "frames/s");
  for (cv::Size s : kSizes) {
    const auto base = m.find("baseline_decode/" + SizeName(s));
    if (base == m.end()) continue;
    for (const char* which : {"baseline_decode", "wht", "naive", "mog2", "knn", "video_to_masks"}) {
      const auto it = m.find(std::string(which) + "/" + SizeName(s));
      if (it == m.end()) continue;
      std::printf("%-20s %10s %12.1f %7.2fx %12.0f\n", which, SizeName(s).c_str(), it->second / 1e3, it->second / base->second,
                  1e9 / it->second);
    }
  }
  return 0;
}
