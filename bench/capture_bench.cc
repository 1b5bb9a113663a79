// The whole capture per frame (`geomocap capture`: decode, segment, extract, track, pose) against
// decoding the same video, measured in the same run: a walk rendered by our synthesiser
// (textured person, textured room) at 640x480 and 320x240, encoded as H.264 and (640x480) as
// MJPG.
//   decode/<codec>/<size>          FrameSource::Next of one frame (no read-ahead)
//   capture/<codec>/<size>         pipeline::Capture, as the CLI runs it, one frame per iteration:
//                                  decode read ahead on a second thread, segment, label, fuse,
//                                  pose (the image fit), the pose into the clip (the set-up before
//                                  the first frame and the clean-up after the last are not timed)
//   capture_serial/<codec>/<size>  the same on one thread: one core's figure
//   points_serial/<codec>/<size>   capture_serial with the fit before issue 21 (the fused points,
//                                  Ceres, 20 iterations): the baseline of the pose's speed-up
//   no_ik_serial/<codec>/<size>    capture_serial without the pose: segment, extract, track, fuse
// The ratios are printed on wall time and on the benchmark thread's CPU time (serial rows: all
// their work is on that thread, so its CPU time is what a loaded machine disturbs least).
// The offline clean-up and the exporters run once per clip (bench/export_bench, bench/retarget_bench).
//
//   build/bench/capture_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "bench_frames.h"
#include "bench_report.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/pipeline/capture.h"
#include "geomocap/pipeline/capture_session.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/synth/sequence.h"

namespace geomocap::bench {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 120;
constexpr double kRealTimeFps = 30;
std::string SizeName(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

struct Clip {
  std::string tag;  // "h264/640x480"
  fs::path video;
  cv::Mat background;
};

// A walk rendered to frames, encoded as H.264 (mp4v where libx264 is missing) or MJPG.
Clip MakeClip(cv::Size size, bool mjpg) {
  Clip c;
  c.tag = std::string(mjpg ? "mjpg/" : "h264/") + SizeName(size);
  const fs::path dir = fs::temp_directory_path() / ("geomocap_capture_bench_" + SizeName(size));
  synth::SequenceOptions o;
  o.motion = "walk";
  o.camera.image_size = size;
  o.num_frames = kFrames;
  o.rgb = true;
  if (!synth::RenderSequence(o, dir).ok()) return c;
  c.background = cv::imread((dir / "front/background.png").string(), cv::IMREAD_COLOR);
  c.video = fs::temp_directory_path() / ("geomocap_capture_bench_" + SizeName(size) + (mjpg ? ".avi" : ".mp4"));
  cv::VideoWriter writer;
  if (mjpg) {
    writer.open(c.video.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kRealTimeFps, size);
  } else {
    writer.open(c.video.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), kRealTimeFps, size);
    if (!writer.isOpened()) writer.open(c.video.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), kRealTimeFps, size);
  }
  char name[64];
  for (int f = 0; f < kFrames && writer.isOpened(); ++f) {
    std::snprintf(name, sizeof name, "frame_%05d.png", f);
    writer.write(cv::imread((dir / "front/frames" / name).string(), cv::IMREAD_COLOR));
  }
  if (!writer.isOpened()) c.video.clear();
  fs::remove_all(dir);
  return c;
}

void Decode(benchmark::State& state, const Clip* clip) {
  LoopingReader reader(clip->video, 0);
  cv::Mat f;
  for (auto _ : state) {
    if (!reader.Next(state, &f)) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(f.data);
  }
}

// The benchmark's frames as Capture's front source: one frame per iteration, for as long as the
// benchmark runs (the video read again from its start, untimed, at its end).
class BenchSource : public media::FrameSource {
 public:
  BenchSource(benchmark::State& state, const Clip& clip, int prefetch) : state_(state), reader_(clip.video, prefetch) {
    info_.kind = "video";
    info_.name = clip.video.string();
    info_.fps = kRealTimeFps;
    info_.size = clip.background.size();
  }
  StatusOr<bool> Next(cv::Mat* bgr, int* index) override {
    if (!state_.KeepRunning()) return false;
    if (!reader_.Next(state_, bgr)) return DataError("decode failed");
    *index = frame_++;
    return true;
  }

 private:
  benchmark::State& state_;
  LoopingReader reader_;
  int frame_ = 0;
};

void Capture(benchmark::State& state, const Clip* clip, int prefetch, pipeline::Pose3dOptions::Fit fit) {
  const fs::path rigs = fs::path(GEOMOCAP_SOURCE_DIR) / "rigs";
  auto rig = rig::LoadRigJson(rigs / "vitruvian.json");
  auto map = rig::LoadBoneMapJson(rigs / "maps/vitruvian.json");
  if (!rig.ok() || !map.ok()) {
    state.SkipWithError("rig");
    return;
  }
  BenchSource source(state, *clip, prefetch);
  pipeline::CaptureJob job;
  job.front = {&source, clip->video.string(), clip->background, "background"};
  job.rig = &*rig;
  job.map = &*map;
  job.options.pose.fit = fit;
  pipeline::CaptureResult result;
  if (Status s = pipeline::Capture(job, nullptr, &result); !s.ok()) state.SkipWithError(s.message().c_str());
  benchmark::DoNotOptimize(result.clip.poses.data());
}

// Without the pose: the same chain up to the 3D points (Track3dRunner on the masks).
void CaptureWithoutPose(benchmark::State& state, const Clip* clip, int prefetch) {
  pipeline::Track3dRunner track{pipeline::Track3dOptions{}};
  segment::Segmenter segmenter{segment::SegmentOptions{}};
  if (!segmenter.SetBackground(clip->background).ok()) state.SkipWithError("background");
  LoopingReader reader(clip->video, prefetch);
  cv::Mat f, mask;
  segment::FrameReport report;
  fusion::TrackedFrame3d points;
  int k = 0;
  for (auto _ : state) {
    if (!reader.Next(state, &f)) state.SkipWithError("decode failed");
    if (!segmenter.Apply(f, k, &mask, &report).ok() || !track.Run(mask, cv::Mat(), k, &points).ok()) state.SkipWithError("track failed");
    ++k;
    benchmark::DoNotOptimize(points.points.data());
  }
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  using Fit = geomocap::pipeline::Pose3dOptions::Fit;
  cv::setNumThreads(1);  // one core's figures, OpenCV's own threads included
  std::vector<Clip> clips;
  const std::pair<cv::Size, bool> kClips[] = {{{640, 480}, false}, {{640, 480}, true}, {{320, 240}, false}};
  clips.reserve(std::size(kClips));
  for (const auto& [size, mjpg] : kClips) {
    clips.push_back(MakeClip(size, mjpg));
    const Clip* clip = &clips.back();
    if (clip->video.empty() || clip->background.empty()) {
      std::fprintf(stderr, "capture_bench: could not prepare the %s clip\n", clip->tag.c_str());
      return 1;
    }
    const std::string& tag = clip->tag;
    benchmark::RegisterBenchmark(("decode/" + tag).c_str(), Decode, clip)->UseRealTime();
    benchmark::RegisterBenchmark(("capture/" + tag).c_str(), Capture, clip, 2, Fit::kImages)->UseRealTime();
    benchmark::RegisterBenchmark(("capture_serial/" + tag).c_str(), Capture, clip, 0, Fit::kImages)->UseRealTime();
    benchmark::RegisterBenchmark(("points_serial/" + tag).c_str(), Capture, clip, 0, Fit::kPoints)->UseRealTime();
    benchmark::RegisterBenchmark(("no_ik_serial/" + tag).c_str(), CaptureWithoutPose, clip, 0)->UseRealTime();
  }
  Medians cpu;
  const Medians m = RunAll(argc, argv, &cpu);
  for (const Clip& c : clips) std::filesystem::remove(c.video);
  if (m.empty()) return 0;
  std::printf("\nPer frame, median of repetitions; ratio = stage / decoding the same frames (same run), on wall and on CPU time;\n"
              "x real time at %.0f fps (wall)\n",
              kRealTimeFps);
  std::printf("%-16s %14s %11s %10s %10s %10s %12s\n", "stage", "video", "us/frame", "x decode", "CPU x dec", "frames/s", "x real time");
  for (const Clip& c : clips) {
    auto find = [&](const Medians& medians, const std::string& name) {
      const auto it = medians.find(name);
      return it != medians.end() ? it : medians.find(name + "/real_time");
    };
    const auto base = find(m, "decode/" + c.tag), base_cpu = find(cpu, "decode/" + c.tag);
    if (base == m.end()) continue;
    for (const char* which : {"decode", "capture", "capture_serial", "points_serial", "no_ik_serial"}) {
      const auto it = find(m, std::string(which) + "/" + c.tag), ic = find(cpu, std::string(which) + "/" + c.tag);
      if (it == m.end()) continue;
      const double cpu_ratio = ic != cpu.end() && base_cpu != cpu.end() ? ic->second / base_cpu->second : 0;
      std::printf("%-16s %14s %11.1f %9.2fx %9.2fx %10.0f %11.1fx\n", which, c.tag.c_str(), it->second / 1e3, it->second / base->second,
                  cpu_ratio, 1e9 / it->second, 1e9 / it->second / kRealTimeFps);
    }
  }
  return 0;
}
