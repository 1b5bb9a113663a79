// Segmentation per frame against decoding the same video, measured in the same run: 48 frames of
// the bundled sample figure dressed and lit by the synthetic appearance model (textured room,
// sensor noise), at 640x480 and 320x240, encoded as MJPG (a common camera format) and H.264
// (what phones and most files hold).
//   decode/<codec>              FrameSource::Next of one frame (media::FrameSource, no read-ahead)
//   <method>                    Segmenter::Apply on decoded frames (decode excluded), one thread
//   video_to_masks/<codec>      decode + wht, the whole `video -> masks` path, decoding read
//                               ahead on a second thread as `geomocap segment` does (wall time)
//   video_to_masks_serial/<codec>  the same on one thread
//
//   build/bench/segment_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/videoio.hpp>

#include "bench_frames.h"
#include "bench_report.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/segment/segmenter.h"
#include "geomocap/synth/appearance.h"

namespace geomocap::bench {
namespace {

namespace fs = std::filesystem;

const cv::Size kSizes[] = {{640, 480}, {320, 240}};
std::string SizeName(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

struct Codec {
  const char* name;
  int fourcc;
  const char* extension;
};
const Codec kCodecs[] = {{"mjpg", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), ".avi"},
                         {"h264", cv::VideoWriter::fourcc('a', 'v', 'c', '1'), ".mp4"}};

struct Clip {
  std::vector<cv::Mat> frames;  // BGR
  cv::Mat background;
  std::vector<fs::path> videos;  // per codec; empty path when the codec cannot be written here
};

Clip MakeClip(cv::Size size) {
  Clip c;
  auto renderer = synth::AppearanceRenderer::Create(size, synth::AppearanceOptions{}, 5);
  if (!renderer.ok()) return c;
  renderer->background().copyTo(c.background);
  int k = 0;
  for (const cv::Mat& mask : SampleMaskFrames(size)) {
    cv::Mat bgr;
    if (!renderer->Render(mask, nullptr, k++, &bgr).ok()) return Clip{};
    c.frames.push_back(bgr);
  }
  for (const Codec& codec : kCodecs) {
    fs::path path = fs::temp_directory_path() / ("geomocap_segment_bench_" + SizeName(size) + codec.extension);
    cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG, codec.fourcc, 25, size);
    if (!writer.isOpened()) path.clear();
    for (const cv::Mat& f : c.frames) {
      if (!path.empty()) writer.write(f);
    }
    c.videos.push_back(path);
  }
  return c;
}

void Decode(benchmark::State& state, const fs::path* video) {
  LoopingReader reader(*video, 0);
  cv::Mat f;
  for (auto _ : state) {
    if (!reader.Next(state, &f)) state.SkipWithError("decode failed");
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

void VideoToMasks(benchmark::State& state, const Clip* clip, const fs::path* video, int prefetch) {
  LoopingReader reader(*video, prefetch);
  segment::Segmenter seg{segment::SegmentOptions{}};
  if (!seg.SetBackground(clip->background).ok()) state.SkipWithError("background");
  cv::Mat f, mask;
  segment::FrameReport r;
  int k = 0;
  for (auto _ : state) {
    if (!reader.Next(state, &f)) state.SkipWithError("decode failed");
    if (!seg.Apply(f, k++, &mask, &r).ok()) state.SkipWithError("segment failed");
    benchmark::DoNotOptimize(mask.data);
  }
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  using geomocap::segment::Method;
  // Segmentation itself is single-threaded; OpenCV's own threads (MOG2, KNN) are held to one
  // too, so that every figure is one core's.
  cv::setNumThreads(1);
  std::vector<Clip> clips;
  clips.reserve(std::size(kSizes));
  const std::pair<const char*, Method> methods[] = {
      {"gauss", Method::kGauss}, {"wht", Method::kWht}, {"naive", Method::kNaive}, {"mog2", Method::kMog2}, {"knn", Method::kKnn}};
  for (cv::Size s : kSizes) {
    clips.push_back(MakeClip(s));
    const Clip* clip = &clips.back();
    if (clip->frames.empty() || clip->videos[0].empty()) {
      std::fprintf(stderr, "segment_bench: could not prepare the %s clip\n", SizeName(s).c_str());
      return 1;
    }
    for (size_t c = 0; c < std::size(kCodecs); ++c) {
      if (clip->videos[c].empty()) {
        std::fprintf(stderr, "segment_bench: no %s encoder here; its rows are left out\n", kCodecs[c].name);
        continue;
      }
      const std::string tag = std::string(kCodecs[c].name) + "/" + SizeName(s);
      benchmark::RegisterBenchmark(("decode/" + tag).c_str(), Decode, &clip->videos[c])->UseRealTime();
      benchmark::RegisterBenchmark(("video_to_masks/" + tag).c_str(), VideoToMasks, clip, &clip->videos[c], 2)->UseRealTime();
      benchmark::RegisterBenchmark(("video_to_masks_serial/" + tag).c_str(), VideoToMasks, clip, &clip->videos[c], 0)
          ->UseRealTime();
    }
    for (const auto& [name, m] : methods) {
      benchmark::RegisterBenchmark((std::string(name) + "/" + SizeName(s)).c_str(), Segment, clip, m);
    }
  }
  const Medians m = RunAll(argc, argv);
  for (const Clip& c : clips) {
    for (const auto& v : c.videos) {
      if (!v.empty()) std::filesystem::remove(v);
    }
  }
  if (m.empty()) return 0;
  std::printf("\nPer frame, median of repetitions; ratio = stage / decoding the same frames (same run)\n");
  std::printf("%-24s %-6s %9s %11s %13s %10s\n", "stage", "codec", "size", "us/frame", "x decode", "frames/s");
  for (cv::Size s : kSizes) {
    for (const Codec& codec : kCodecs) {
      const std::string tag = std::string(codec.name) + "/" + SizeName(s);
      // Multi-threaded benchmarks report wall time under a "/real_time" suffix.
      auto find = [&](const std::string& name) {
        const auto it = m.find(name);
        return it != m.end() ? it : m.find(name + "/real_time");
      };
      const auto base = find("decode/" + tag);
      if (base == m.end()) continue;
      for (const char* which : {"decode", "video_to_masks", "video_to_masks_serial", "gauss", "wht", "naive", "mog2", "knn"}) {
        const bool per_codec = std::string(which).rfind("decode", 0) == 0 || std::string(which).rfind("video", 0) == 0;
        const auto it = find(std::string(which) + "/" + (per_codec ? tag : SizeName(s)));
        if (it == m.end()) continue;
        std::printf("%-24s %-6s %9s %11.1f %12.2fx %10.0f\n", which, per_codec ? codec.name : "-", SizeName(s).c_str(),
                    it->second / 1e3, it->second / base->second, 1e9 / it->second);
      }
    }
  }
  return 0;
}
