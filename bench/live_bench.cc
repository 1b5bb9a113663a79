// `geomocap live`'s chain played in real time: a walk rendered by our synthesiser (textured
// person, textured room) at 640x480 and 320x240, H.264, 30 fps, played at its rate through
// live::PacedSource into pipeline::Capture (the causal chain, no clip kept), each frame's pose
// formatted as the stream's message (world transforms, silhouette outline, labels) and handed to
// a live::WsServer with one client reading the stream, as the command does. Per playthrough:
//   latency p50 / p95   a frame's arrival (when it was due) to its pose message handed to the
//                       network thread, ms
//   dropped             frames the paced source skipped as stale (the chain fell behind)
// Baseline in the same run: decode/<size>, FrameSource::Next of one frame; the ratio printed is
// the chain's work per frame (its busy time: latency minus nothing, measured from the frame's
// hand-over to its message) to decoding one frame, and p95 to the 33.3 ms frame period.
//
//   build/bench/live_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <vector>

// GCC 12 at -O2: -Wnull-dereference inside Asio once inlined here (a false positive, as in
// src/live/ws_server.cc).
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "bench_frames.h"
#include "bench_report.h"
#include "geomocap/core/percentile.h"
#include "geomocap/exporters/joint_names.h"
#include "geomocap/live/paced_source.h"
#include "geomocap/live/pose_message.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/pipeline/capture_session.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/synth/sequence.h"
#include "ws_server.h"

namespace geomocap::bench {
namespace {

namespace fs = std::filesystem;
using live::Clock;

constexpr int kFrames = 120;
constexpr double kFps = 30;
std::string SizeName(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

struct Clip {
  std::string tag;
  fs::path video;
  cv::Mat background;
};

Clip MakeClip(cv::Size size) {
  Clip c;
  c.tag = SizeName(size);
  const fs::path dir = fs::temp_directory_path() / ("geomocap_live_bench_" + c.tag);
  synth::SequenceOptions o;
  o.motion = "walk";
  o.camera.image_size = size;
  o.num_frames = kFrames;
  o.rgb = true;
  if (!synth::RenderSequence(o, dir).ok()) return c;
  c.background = cv::imread((dir / "front/background.png").string(), cv::IMREAD_COLOR);
  c.video = fs::temp_directory_path() / ("geomocap_live_bench_" + c.tag + ".mp4");
  cv::VideoWriter writer(c.video.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), kFps, size);
  if (!writer.isOpened()) writer.open(c.video.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), kFps, size);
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

// What the command's sink does per frame, with the latencies kept.
class Sink : public pipeline::CaptureSink {
 public:
  Sink(live::WsServer* server, const live::PacedSource* source, const rig::BoneMap* map) : server_(server), source_(source), map_(map) {}
  Status OnFrame(const pipeline::CaptureFrame& f) override {
    if (names_.empty()) {
      skeleton_ = f.runner->poser().skeleton();
      names_ = exporters::ExportJointNames(skeleton_, exporters::BoneNames::kRetarget, map_, true);
      world_.resize(skeleton_.joints.size());
      server_->SetSkeleton(live::FormatSkeletonMessage(skeleton_, names_, {}), "");
    }
    live::PoseSample s;
    s.frame = f.frame;
    s.seq = seq_++;
    s.person = !f.quality->lost();
    if (!f.poses.empty()) {
      s.pose = &f.poses.back().pose;
      rig::ComputeWorldTransforms(skeleton_, *s.pose, world_);
      s.world = world_;
    }
    live::SilhouetteOutline(f.front_view->mask, 1.5, 160, &outline_);
    s.labels = f.front_labels;
    s.outline = &outline_;
    const auto arrival = source_->Arrival(f.frame);
    const Clock::time_point now = Clock::now();
    s.latency_ms = arrival ? std::chrono::duration<double, std::milli>(now - *arrival).count() : 0;
    live::FormatPoseMessage(s, names_, &text_);
    server_->Publish(text_);
    if (arrival) latencies_.push_back(s.latency_ms);
    return Status::Ok();
  }
  std::vector<double> latencies_;

 private:
  live::WsServer* server_;
  const live::PacedSource* source_;
  const rig::BoneMap* map_;
  rig::Skeleton skeleton_;
  std::vector<std::string> names_;
  std::vector<Eigen::Isometry3d> world_;
  std::vector<cv::Point> outline_;
  std::string text_;
  long seq_ = 0;
};

// Every playthrough's frames, over the repetitions.
struct Results {
  std::vector<double> latencies_ms;
  long dropped = 0, frames = 0;
};

// One playthrough per iteration; its figures go into `results` and the benchmark's counters.
void Live(benchmark::State& state, const Clip* clip, Results* results) {
  const fs::path rigs = fs::path(GEOMOCAP_SOURCE_DIR) / "rigs";
  auto rig = rig::LoadRigJson(rigs / "vitruvian.json");
  auto map = rig::LoadBoneMapJson(rigs / "maps/vitruvian.json");
  live::WsServerOptions wo;
  auto server = live::WsServer::Start(wo);
  if (!rig.ok() || !map.ok() || !server.ok()) {
    state.SkipWithError("set-up");
    return;
  }
  // One client reading the stream, as a page would.
  namespace net = boost::asio;
  namespace websocket = boost::beast::websocket;
  net::io_context ioc;
  websocket::stream<net::ip::tcp::socket> ws(ioc);
  net::ip::tcp::resolver resolver(ioc);
  net::connect(ws.next_layer(), resolver.resolve("127.0.0.1", std::to_string((*server)->port())));
  ws.handshake("127.0.0.1:" + std::to_string((*server)->port()), "/stream");
  std::thread reader([&ws] {
    boost::beast::flat_buffer b;
    boost::beast::error_code ec;
    while (!ec) {
      ws.read(b, ec);
      b.consume(b.size());
    }
  });
  std::vector<double> all;
  long dropped = 0, frames = 0;
  for (auto _ : state) {
    media::FrameSourceOptions so;
    so.prefetch = 2;  // as the command
    auto source = media::FrameSource::Open(clip->video.string(), so);
    if (!source.ok()) {
      state.SkipWithError(source.status().message().c_str());
      break;
    }
    live::PacedSource paced(source->get(), {});
    pipeline::CaptureJob job;
    job.front = {&paced, clip->video.string(), clip->background, "background"};
    job.rig = &*rig;
    job.map = &*map;
    job.options.pose.proportion_frames = 0;
    job.make_clip = false;
    Sink sink(server->get(), &paced, &*map);
    pipeline::CaptureResult result;
    if (Status s = pipeline::Capture(job, &sink, &result); !s.ok()) state.SkipWithError(s.message().c_str());
    all.insert(all.end(), sink.latencies_.begin(), sink.latencies_.end());
    dropped += paced.dropped();
    frames += paced.returned() + paced.dropped();
  }
  server->reset();  // closes the client's stream
  reader.join();
  results->latencies_ms.insert(results->latencies_ms.end(), all.begin(), all.end());
  results->dropped += dropped;
  results->frames += frames;
  state.counters["p50_ms"] = Percentile(all, 0.5);
  state.counters["p95_ms"] = Percentile(all, 0.95);
  state.counters["max_ms"] = all.empty() ? 0 : *std::max_element(all.begin(), all.end());
  state.counters["dropped"] = static_cast<double>(dropped);
  state.counters["frames"] = static_cast<double>(frames);
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  cv::setNumThreads(1);  // one core's chain, OpenCV's own threads included
  std::vector<Clip> clips;
  const cv::Size kSizes[] = {{640, 480}, {320, 240}};
  clips.reserve(std::size(kSizes));
  std::vector<Results> results(std::size(kSizes));
  for (const cv::Size size : kSizes) {
    clips.push_back(MakeClip(size));
    if (clips.back().video.empty() || clips.back().background.empty()) {
      std::fprintf(stderr, "live_bench: could not prepare the %s clip\n", clips.back().tag.c_str());
      return 1;
    }
    const Clip* clip = &clips.back();
    benchmark::RegisterBenchmark(("decode/" + clip->tag).c_str(), Decode, clip)->UseRealTime();
    benchmark::RegisterBenchmark(("live/" + clip->tag).c_str(), Live, clip, &results[clips.size() - 1])->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);
  }
  const Medians m = RunAll(argc, argv);
  for (const Clip& c : clips) std::filesystem::remove(c.video);
  if (m.empty()) return 0;
  std::printf("\nPlayed at %.0f fps (frame period %.1f ms); latency = a frame's arrival (when due) to its pose message handed to the\n"
              "network, over every frame of every repetition; ratio = latency / decoding one frame (decode/<size>, same run)\n",
              kFps, 1000 / kFps);
  std::printf("%-10s %12s %9s %9s %9s %10s %10s %12s %14s\n", "video", "decode ms", "p50 ms", "p95 ms", "max ms", "p50 x dec", "p95 x dec",
              "p95/period", "dropped/frames");
  for (size_t k = 0; k < clips.size(); ++k) {
    const Clip& c = clips[k];
    auto d = m.find("decode/" + c.tag);
    if (d == m.end()) d = m.find("decode/" + c.tag + "/real_time");
    const Results& r = results[k];
    if (d == m.end() || r.latencies_ms.empty()) continue;
    const double dec = d->second / 1e6, p50 = geomocap::Percentile(r.latencies_ms, 0.5), p95 = geomocap::Percentile(r.latencies_ms, 0.95);
    std::printf("%-10s %12.2f %9.1f %9.1f %9.1f %9.1fx %9.1fx %12.2f %8ld/%ld\n", c.tag.c_str(), dec, p50, p95,
                *std::max_element(r.latencies_ms.begin(), r.latencies_ms.end()), p50 / dec, p95 / dec, p95 / (1000 / kFps), r.dropped,
                r.frames);
  }
  return 0;
}
