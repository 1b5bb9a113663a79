// geomocap live: a camera (or a video file played at its own rate) drives an avatar in the
// browser and in VTuber tools, frame by frame. The capture is pipeline::Capture, the library
// session every front end runs, on a live::PacedSource (a video file behaves as a camera:
// frames arrive at their rate, stale ones are skipped when the chain falls behind); its sink
// sends each frame's pose as it is solved to the WebSocket clients (live::WsServer, which never
// lets a client stall the capture) and to a VMC receiver. --record writes the clip of the
// frames seen, committed at the end of the input or at Ctrl-C, all or none.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "capture_command.h"
#include "commands.h"
#include "common.h"
#include "geomocap/core/percentile.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/exporters/joint_names.h"
#include "geomocap/live/paced_source.h"
#include "geomocap/live/pose_message.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/pipeline/capture_session.h"
#include "geomocap/pipeline/retarget_files.h"
#include "geomocap/pipeline/track_labeller.h"
#include "geomocap/rig/kinematics.h"
#include "interrupt.h"
#include "output_set.h"
#include "vmc_sender.h"
#include "ws_server.h"

extern char** environ;

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

struct LiveArgs {
  std::string input, side;
  std::string background;
  int background_frames = 0;
  int learn_frames = segment::SegmentOptions{}.background_frames;
  std::string avatar;
  int port = 0;
  std::string vmc;
  std::string record;
  bool no_browser = false;
  bool quiet = false;
  bool wait_client = false;
  double height_m = 1.75;
  std::string profile = "biped_standing";
  std::string method = "gauss";
  std::string fit = "images";
  std::string rig = (fs::path(DefaultRigsDir()) / "vitruvian.json").string();
  std::string rig_map = (fs::path(DefaultRigsDir()) / "maps" / "vitruvian.json").string();
};

int Fail(const Status& s) { return cli::Fail("live", s); }
int Usage(const Status& s) { return cli::Usage("live", s); }

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The viewer's folder: $GEOMOCAP_VIEWER_DIR, else the source tree's (compiled in).
fs::path ViewerDir() {
  if (const char* dir = std::getenv("GEOMOCAP_VIEWER_DIR"); dir != nullptr && *dir != '\0') return dir;
  return fs::path(GEOMOCAP_SOURCE_DIR) / "examples" / "viewer";
}

Status CheckUsage(const LiveArgs& a) {
  if (!a.background.empty() && a.background_frames > 0) {
    return InvalidArgumentError("--background and --background-frames: give one way to know the empty scene");
  }
  if (!a.record.empty() && Lower(fs::path(a.record).extension().string()) != ".bvh") {
    return InvalidArgumentError("--record " + a.record + ": the name must end in .bvh");
  }
  if (!a.avatar.empty()) {
    const std::string ext = Lower(fs::path(a.avatar).extension().string());
    if (ext != ".glb" && ext != ".vrm") return InvalidArgumentError("--avatar " + a.avatar + ": the name must end in .glb or .vrm");
  }
  return Status::Ok();
}

double UnixMs(std::chrono::steady_clock::time_point t) {
  // The system clock's reading of a steady-clock instant: both clocks read now, once per call.
  const auto now_steady = std::chrono::steady_clock::now();
  const auto now_system = std::chrono::system_clock::now();
  const auto at = now_system - std::chrono::duration_cast<std::chrono::system_clock::duration>(now_steady - t);
  return std::chrono::duration<double, std::milli>(at.time_since_epoch()).count();
}

// The sink: each frame's pose to the stream and the VMC receiver as soon as it is solved.
class LiveSink : public pipeline::CaptureSink {
 public:
  LiveSink(live::WsServer* server, live::VmcSender* vmc, const live::PacedSource* source, const rig::BoneMap* map,
           live::StreamInfo info, const pipeline::CharacterFile* avatar)
      : server_(server), vmc_(vmc), source_(source), map_(map), info_(std::move(info)), avatar_(avatar) {}

  // The skeleton message and the avatar before the first frame, so that a page can be ready
  // (its avatar loaded) when the poses begin: the poser's skeleton is the rig at the subject's
  // height, its proportions never refitted live (proportion_frames 0); OnFrame checks that.
  Status Announce(const rig::Skeleton& skeleton) { return Start(skeleton); }

  Status OnFrame(const pipeline::CaptureFrame& f) override {
    if (!started_ || !SameSkeleton(f.runner->poser().skeleton())) GEOMOCAP_RETURN_IF_ERROR(Start(f.runner->poser().skeleton()));
    if (vmc_ != nullptr && !vmc_->has_skeleton()) GEOMOCAP_RETURN_IF_ERROR(vmc_->SetSkeleton(f.runner->poser().skeleton(), *map_));
    const pipeline::PoseFrame* pose = f.poses.empty() ? nullptr : &f.poses.back();
    live::SilhouetteOutline(f.front_view->mask, 1.5, 160, &outline_);
    return Send(f.frame, !f.quality->lost(), pose, f.front_labels);
  }

  Status OnFinish(std::span<const pipeline::PoseFrame> poses) override {
    for (const pipeline::PoseFrame& p : poses) GEOMOCAP_RETURN_IF_ERROR(Send(p.frame, true, &p, nullptr));
    return Status::Ok();
  }

  long frames() const { return seq_; }
  const std::vector<double>& latencies_ms() const { return latencies_ms_; }

 private:
  // The skeleton message and our avatar, once the poser's skeleton is known (at the first frame);
  // with --avatar, the bones the page drives on it: each role both maps resolve to a joint.
  Status Start(const rig::Skeleton& skeleton) {
    if (avatar_ != nullptr) {
      GEOMOCAP_ASSIGN_OR_RETURN(const rig::ResolvedBoneMap ours, rig::ResolveBoneMap(*map_, skeleton));
      const retarget::Character& c = avatar_->character;
      info_.avatar_bones.clear();
      for (int r = 0; r < rig::kNumBoneRoles; ++r) {
        const rig::ResolvedBonePoint &a = c.roles[static_cast<size_t>(r)], &o = ours[static_cast<size_t>(r)];
        if (a.joint < 0 || a.end_site || o.joint < 0 || o.end_site) continue;
        info_.avatar_bones.push_back({rig::BoneRoleName(static_cast<rig::BoneRole>(r)), c.skeleton.joints[static_cast<size_t>(a.joint)].name, o.joint});
      }
      std::vector<Eigen::Isometry3d> rest(c.skeleton.joints.size());
      rig::ComputeWorldTransforms(c.skeleton, c.rest, rest);
      const auto at = [&](rig::BoneRole role) { return rest[static_cast<size_t>(c.roles[static_cast<size_t>(role)].joint)].translation(); };
      Eigen::Vector3d forward = (at(rig::BoneRole::kLeftHip) - at(rig::BoneRole::kRightHip)).cross(Eigen::Vector3d::UnitY());
      forward.y() = 0;
      info_.avatar_forward = forward.norm() > 1e-9 ? forward.normalized() : Eigen::Vector3d::UnitZ();
    }
    names_ = exporters::ExportJointNames(skeleton, exporters::BoneNames::kRetarget, map_, true);
    world_.resize(skeleton.joints.size());
    rig::Clip rest;
    rest.skeleton = skeleton;
    rest.poses.push_back(rig::RestPose(skeleton));
    exporters::GltfExportOptions gltf;
    gltf.map = map_;
    gltf.bone_axes = exporters::BoneAxes::kWorld;  // node rotations are the stream's local rotations
    gltf.animation_name = "rest";
    std::string glb;
    GEOMOCAP_RETURN_IF_ERROR(exporters::StreamGlb(rest, gltf, [&](std::string_view b) { glb.append(b); }));
    skeleton_ = skeleton;
    server_->SetSkeleton(live::FormatSkeletonMessage(skeleton, names_, info_), std::move(glb));
    started_ = true;
    return Status::Ok();
  }

  bool SameSkeleton(const rig::Skeleton& s) const {
    if (s.joints.size() != skeleton_.joints.size()) return false;
    for (size_t j = 0; j < s.joints.size(); ++j) {
      if (s.joints[j].parent != skeleton_.joints[j].parent || !s.joints[j].rest_offset.isApprox(skeleton_.joints[j].rest_offset, 1e-12)) return false;
    }
    return true;
  }

  Status Send(int frame, bool person, const pipeline::PoseFrame* pose, const label::TrackedFrame* labels) {
    live::PoseSample s;
    s.frame = frame;
    s.seq = seq_++;
    s.time_s = frame / info_.fps;
    s.person = person;
    if (pose != nullptr) {
      s.residual_m = pose->residual_m;
      s.pose = &pose->pose;
      if (!rig::ComputeWorldTransforms(skeleton_, pose->pose, world_)) return InternalError("live: frame " + std::to_string(frame) + ": a pose of another skeleton");
      s.world = world_;
    }
    s.labels = labels;
    s.outline = labels != nullptr ? &outline_ : nullptr;
    s.dropped_input = source_->dropped();
    const std::optional<live::Clock::time_point> arrival = source_->Arrival(frame);
    const live::Clock::time_point now = live::Clock::now();
    const live::Clock::time_point arrived = arrival.value_or(now);
    s.arrival_unix_ms = UnixMs(arrived);
    s.sent_unix_ms = UnixMs(now);
    s.latency_ms = std::chrono::duration<double, std::milli>(now - arrived).count();
    live::FormatPoseMessage(s, names_, &text_);
    server_->Publish(text_);
    if (vmc_ != nullptr && pose != nullptr) GEOMOCAP_RETURN_IF_ERROR(vmc_->Send(pose->pose, s.time_s));
    if (arrival) latencies_ms_.push_back(s.latency_ms);
    return Status::Ok();
  }

  live::WsServer* server_;
  live::VmcSender* vmc_;
  const live::PacedSource* source_;
  const rig::BoneMap* map_;
  live::StreamInfo info_;
  const pipeline::CharacterFile* avatar_;  // --avatar; null: ours
  bool started_ = false;
  rig::Skeleton skeleton_;
  std::vector<std::string> names_;
  std::vector<Eigen::Isometry3d> world_;
  std::vector<cv::Point> outline_;
  std::string text_;
  long seq_ = 0;
  std::vector<double> latencies_ms_;
};

// xdg-open on the URL when there is a display; its output would only clutter ours.
void OpenBrowser(const std::string& url, bool quiet) {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((display == nullptr || *display == '\0') && (wayland == nullptr || *wayland == '\0')) {
    if (!quiet) std::fprintf(stderr, "geomocap live: no display (DISPLAY, WAYLAND_DISPLAY): open the URL in a browser\n");
    return;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  std::string program = "xdg-open", arg = url;
  char* argv[] = {program.data(), arg.data(), nullptr};
  pid_t pid = -1;
  if (posix_spawnp(&pid, "xdg-open", &actions, nullptr, argv, environ) != 0 && !quiet) {
    std::fprintf(stderr, "geomocap live: cannot run xdg-open: open the URL in a browser\n");
  }
  posix_spawn_file_actions_destroy(&actions);
}

int RunLive(const LiveArgs& a) {
  if (Status s = CheckUsage(a); !s.ok()) return Usage(s);
  pipeline::CaptureOptions options;
  if (!segment::ParseMethod(a.method, &options.segment.method)) return Usage(InvalidArgumentError("--method: unknown '" + a.method + "'"));
  options.segment.background_frames = a.learn_frames;
  auto profile = pipeline::FindProfile(a.profile, DefaultProfilesDir());
  if (!profile.ok()) return Fail(profile.status());
  options.track.front.tracker.profile = options.track.side.tracker.profile = *profile;
  options.pose.height_m = a.height_m;
  if (!pipeline::ParsePoseFit(a.fit, &options.pose.fit)) return Usage(InvalidArgumentError("--fit: unknown '" + a.fit + "'"));
  options.pose.proportion_frames = 0;  // causal: every frame's pose at once, none held back
  auto rig = rig::LoadRigJson(a.rig);
  if (!rig.ok()) return Fail(rig.status());
  auto map = rig::LoadBoneMapJson(a.rig_map);
  if (!map.ok()) return Fail(map.status());
  std::optional<pipeline::CharacterFile> avatar;
  if (!a.avatar.empty()) {
    std::error_code ec;
    if (!fs::is_regular_file(a.avatar, ec)) return Fail(IoError("--avatar " + a.avatar + ": no such file"));
    auto loaded = pipeline::LoadCharacterFile(a.avatar, "auto");  // its bone map found by its names
    if (!loaded.ok()) return Fail(loaded.status().WithContext("--avatar: "));
    avatar = std::move(*loaded);
  }
  const fs::path viewer_dir = ViewerDir();
  for (const char* name : {"live.html", "live.bundle.js"}) {
    std::error_code ec;
    if (!fs::is_regular_file(viewer_dir / name, ec)) {
      return Fail(IoError("the live page's " + (viewer_dir / name).string() + " is missing (GEOMOCAP_VIEWER_DIR names its folder)"));
    }
  }

  // Inputs.
  media::FrameSourceOptions so;
  so.prefetch = 2;  // decoding overlaps the capture's work on the second core
  std::unique_ptr<media::FrameSource> sources[2];
  for (int v = 0; v < (a.side.empty() ? 1 : 2); ++v) {
    auto opened = media::FrameSource::Open(v == 0 ? a.input : a.side, so);
    if (!opened.ok()) return Fail(opened.status());
    sources[v] = std::move(*opened);
    if (Status s = CheckFrameSize("video '" + (v == 0 ? a.input : a.side) + "'", sources[v]->info().size); !s.ok()) return Fail(s);
  }
  live::PacedSourceOptions po;
  po.pace = sources[0]->info().kind != "camera";
  po.stop = [] { return Interrupted(); };
  live::PacedSource paced(sources[0].get(), po, sources[1].get());

  // Outputs, checked before any work.
  OutputSet outputs;
  for (const std::string& input : {a.input, a.side, a.background, a.avatar, a.rig, a.rig_map}) outputs.AddInput(input);
  AtomicFile* record = outputs.AddFile(a.record, "--record");
  if (Status s = outputs.Open(); !s.ok()) return Fail(s);

  pipeline::CaptureJob job;
  job.front.source = &paced;
  job.front.name = a.input;
  job.side.source = sources[1].get();
  job.side.name = a.side;
  if (!a.background.empty()) {
    job.front.plate = cv::imread(a.background, cv::IMREAD_COLOR);
    job.front.plate_name = a.background;
    if (job.front.plate.empty()) return Fail(DataError("--background '" + a.background + "': not a readable image file"));
  }
  job.background.empty_frames = a.background_frames;
  job.background.learn_frames = a.learn_frames;
  job.rig = &*rig;
  job.map = &*map;
  job.options = options;
  job.fps = paced.fps();
  job.make_clip = record != nullptr;
  // The recording is frame for frame the poses streamed: no smoothing and no ground plane (both
  // need the whole clip, which a live stream never has).
  job.cleanup.smoother = pipeline::Smoother::kNone;
  job.cleanup.ground = false;
  job.cleanup.foot_lock = pipeline::FootLockMode::kNever;

  // The network outputs.
  std::unique_ptr<live::VmcSender> vmc;
  if (!a.vmc.empty()) {
    auto opened = live::VmcSender::Open(a.vmc);
    if (!opened.ok()) return opened.status().code() == StatusCode::kInvalidArgument ? Usage(opened.status()) : Fail(opened.status());
    vmc = std::move(*opened);
  }
  live::WsServerOptions wo;
  wo.port = a.port;
  wo.viewer_dir = viewer_dir;
  wo.avatar = a.avatar;
  std::mutex log_mutex;
  wo.log = [&log_mutex, quiet = a.quiet](const std::string& line) {
    if (quiet) return;
    std::lock_guard<std::mutex> lock(log_mutex);
    std::fprintf(stderr, "geomocap %s\n", line.c_str());
  };
  auto server = live::WsServer::Start(wo);
  if (!server.ok()) return Fail(server.status());
  const std::string url = "http://127.0.0.1:" + std::to_string((*server)->port()) + "/";
  std::printf("%s\n", url.c_str());
  std::fflush(stdout);
  if (!a.quiet) {
    std::fprintf(stderr, "geomocap live: %s at %.3g fps, the page and the stream (ws://127.0.0.1:%d/stream) on 127.0.0.1:%d; Ctrl-C ends%s\n",
                 a.input.c_str(), paced.fps(), (*server)->port(), (*server)->port(), record != nullptr ? " and commits the recording" : "");
  }
  if (!a.no_browser) OpenBrowser(url, a.quiet);

  live::StreamInfo info;
  info.source = a.input;
  info.fps = paced.fps();
  info.image_size = paced.info().size;
  info.avatar_url = a.avatar.empty() ? "/avatar.glb" : "/avatar/" + fs::path(a.avatar).filename().string();
  info.avatar_map = a.avatar.empty() ? "" : "auto";
  LiveSink sink(server->get(), vmc.get(), &paced, &*map, info, avatar ? &*avatar : nullptr);
  {
    pipeline::Pose3dOptions pose = options.pose;
    pose.one_camera = a.side.empty();
    auto poser = pipeline::Pose3dRunner::Create(*rig, *map, pose);
    if (!poser.ok()) return Fail(poser.status());
    if (Status s = sink.Announce(poser->skeleton()); !s.ok()) return Fail(s);
  }
  if (a.wait_client) {
    // Ready: a client that said hello (the page does once its avatar is loaded).
    while ((*server)->stats().clients_ready == 0 && !Interrupted()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pipeline::CaptureResult result;
  const Status captured = pipeline::Capture(job, &sink, &result);
  const live::WsServerStats net = (*server)->stats();
  if (!captured.ok()) return Fail(captured);
  if (record != nullptr) {
    const exporters::BvhExportOptions bvh = PresetBvhOptions(*exporters::FindTargetPreset("blender"), *map);
    if (Status s = exporters::StreamBvh(result.clip, bvh, [&](std::string_view b) { record->Write(b); }); !s.ok()) return Fail(s);
    if (Status s = outputs.Commit(); !s.ok()) return Fail(s);
  }
  const std::vector<double>& lat = sink.latencies_ms();
  std::fprintf(stderr,
               "geomocap live: %s %ld frames streamed (%ld stale input frames skipped), arrival to message p50 %.1f ms, p95 %.1f ms; "
               "%ld clients (%ld dropped for bad messages), %ld messages sent, %ld stale ones dropped for slow clients%s%s\n",
               paced.stopped() ? "interrupted:" : "input ended:", sink.frames(), paced.dropped(), geomocap::Percentile(lat, 0.5), geomocap::Percentile(lat, 0.95),
               net.clients_total, net.clients_dropped, net.messages_sent, net.messages_dropped,
               vmc ? ("; " + std::to_string(vmc->sent()) + " VMC bundles to " + a.vmc).c_str() : "",
               record != nullptr ? ("; recorded frames " + std::to_string(result.first_frame) + "-" + std::to_string(result.last_frame) + " to " + a.record).c_str() : "");
  for (const std::string& w : result.summary.warnings) Warn("live", w);
  return kExitOk;
}

}  // namespace

void AddLiveCommand(CLI::App& app, Runner* runner) {
  auto a = std::make_shared<LiveArgs>();
  CLI::App* cmd = app.add_subcommand("live", "A camera (or a video at its own rate) drives an avatar in the browser and in VTuber tools (VMC), live");
  cmd->add_option("input", a->input, "A camera index (0, 1, ...) or a video file, played at its own frame rate")->required();
  cmd->add_option("--side", a->side, "A second, lateral camera or video of the same take, frame for frame");
  cmd->add_option("--background", a->background, "A plate of the empty scene (front view)");
  cmd->add_option("--background-frames", a->background_frames, "The input's first N frames show the empty scene: the background, not captured")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--learn-frames", a->learn_frames, "Without a plate or --background-frames: the background is the median of this many first frames")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--avatar", a->avatar, "A .glb or .vrm the page drives instead of ours (retargeted by its bone map)");
  cmd->add_option("--port", a->port, "The port on 127.0.0.1 for the page and the stream (0: any free one); the URL is printed on stdout")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--vmc", a->vmc, "Also send every pose as VMC protocol (OSC over UDP) to HOST:PORT (VTuber tools listen on 39539)");
  cmd->add_option("--record", a->record, "Write the clip of the frames seen to this BVH at the end (or at Ctrl-C), all or none");
  cmd->add_flag("--no-browser", a->no_browser, "Only print the URL; without it xdg-open opens it when there is a display");
  cmd->add_flag("--wait-client", a->wait_client, "Read no frame before a client is ready (the page says hello once its avatar is loaded): a video then starts with the page");
  cmd->add_flag("-q,--quiet", a->quiet, "Nothing on stderr but errors and the final summary");
  cmd->add_option("--height", a->height_m, "The subject's height, metres")->check(CLI::Range(0.3, 3.0))->capture_default_str();
  cmd->add_option("--profile", a->profile, "Tracking profile: biped_standing, wheelchair, tennis or a JSON file")->capture_default_str();
  cmd->add_option("--method", a->method, "Segmentation: gauss, wht, naive, mog2 or knn")
      ->check(CLI::IsMember({"gauss", "wht", "naive", "mog2", "knn"}))
      ->capture_default_str();
  cmd->add_option("--fit", a->fit, "How the rig is fitted: images or points")->check(CLI::IsMember({"images", "points"}))->capture_default_str();
  cmd->add_option("--rig", a->rig, "Rig definition posed by IK")->capture_default_str();
  cmd->add_option("--rig-map", a->rig_map, "The rig's bone map")->capture_default_str();
  cmd->footer("The page's files come from $GEOMOCAP_VIEWER_DIR when set, else from the source tree's examples/viewer. Protocol: docs/LIVE.md.");
  cmd->callback([a, runner] { *runner = [a] { return RunLive(*a); }; });
}

}  // namespace geomocap::cli
