// geomocap roundtrip: a motion rendered to synthetic video, captured back, compared with the
// truth (pipeline/roundtrip.h): how well capture does on that kind of motion.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "capture_command.h"
#include "commands.h"
#include "common.h"
#include "output_set.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/pipeline/roundtrip.h"
#include "geomocap/pipeline/sequence_spec.h"
#include "geomocap/rig/rig_json.h"
#include "interrupt.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

struct RoundtripArgs {
  std::string motion, bvh, map;
  bool side = false;
  std::string size = "640x480";
  int frames = 0;
  int max_frames = 300;
  double fps = 30;
  double height_m = 1.75;
  std::string smooth = "medium";
  std::string keep;
  std::string format = "md";
  std::string out;
  std::string clip;  // the captured clip as BVH
  int ik_iterations = 0;  // 0: the fit's default
  std::string sequence;  // a manifest of one sequence (bench/sequences_hard/*.json)
  double yaw_deg = 0, pitch_deg = 0;
  std::string body = "average", clothing = "tight";
  int start_frame = 0;
  std::string fit = "images";
  std::string labels = "tracked";
  std::string rig = (fs::path(DefaultRigsDir()) / "vitruvian.json").string();
  std::string rig_map = (fs::path(DefaultRigsDir()) / "maps" / "vitruvian.json").string();
};

int Fail(const Status& s) { return cli::Fail("roundtrip", s); }

int RunRoundtrip(const RoundtripArgs& a) {
  if (a.motion.empty() + a.bvh.empty() + a.sequence.empty() != 2) {
    return Usage("roundtrip", InvalidArgumentError("give one of --motion NAME, --bvh FILE --map MAP or --sequence MANIFEST"));
  }
  pipeline::RoundtripOptions o;
  std::string title;
  if (!a.sequence.empty()) {
    // A benchmark manifest's sequence: what it renders (camera, body, clothing, segment of the
    // clip, size, rate), captured with one view, or two when --side and the manifest has both.
    auto specs = pipeline::LoadSequenceSpecs({a.sequence});
    if (!specs.ok()) return Fail(specs.status());
    if (specs->size() != 1) {
      return Usage("roundtrip", InvalidArgumentError("--sequence '" + a.sequence + "' declares " + std::to_string(specs->size()) +
                                                     " sequences; give a manifest of one"));
    }
    o.render = specs->front().options;
    if (a.side && o.render.views != synth::ViewSet::kBoth) {
      return Usage("roundtrip", InvalidArgumentError("--side: sequence '" + specs->front().name + "' has no side view"));
    }
    o.render.views = a.side ? synth::ViewSet::kBoth : synth::ViewSet::kFront;
    o.render.noise = synth::NoiseOptions{};  // the masks' noise models: the capture segments the video itself
    title = specs->front().name;
  } else {
    o.render.motion = a.motion.empty() ? o.render.motion : a.motion;
    o.render.bvh_path = a.bvh;
    o.render.bone_map_path = a.map;
    o.render.views = a.side ? synth::ViewSet::kBoth : synth::ViewSet::kFront;
    int w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(a.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 8192 || h > 8192) {
      return Usage("roundtrip", InvalidArgumentError("--size '" + a.size + "': expected WxH, each in [16, 8192]"));
    }
    o.render.camera.image_size = cv::Size(w, h);
    o.render.num_frames = a.frames;
    o.render.max_frames = a.max_frames;
    o.render.start_frame = a.start_frame;
    o.render.frame_rate_hz = a.fps;
    o.render.body.height_m = a.height_m;
    o.render.yaw_deg = a.yaw_deg;
    o.render.pitch_deg = a.pitch_deg;
    synth::ParseBodyShape(a.body, &o.render.body.shape);  // CLI11 checked them
    synth::ParseClothing(a.clothing, &o.render.body.clothing);
    title = a.bvh.empty() ? a.motion : fs::path(a.bvh).filename().string();
  }
  title += a.side ? ", two views" : ", one view";
  if (Status s = o.render.Validate(); !s.ok()) return Fail(s);
  pipeline::SmoothLevel level = pipeline::SmoothLevel::kMedium;
  pipeline::ParseSmoothLevel(a.smooth, &level);  // CLI11 checked it
  pipeline::SetSmoothing(level, pipeline::Smoother::kButterworth, o.render.frame_rate_hz, &o.cleanup);  // as capture's defaults
  o.work_dir = a.keep;
  pipeline::ParsePoseFit(a.fit, &o.capture.pose.fit);
  o.labels = a.labels == "truth" ? pipeline::RoundtripOptions::Labels::kTruthVisible
             : a.labels == "truth-all" ? pipeline::RoundtripOptions::Labels::kTruthAll
                                       : pipeline::RoundtripOptions::Labels::kTracked;
  if (a.ik_iterations > 0) {
    o.capture.pose.solver.max_iterations = a.ik_iterations;
    o.capture.pose.body_fit.max_iterations = a.ik_iterations;
  }
  o.cancelled = [] { return Interrupted(); };
  o.capture.pose.solver.cancelled = o.cancelled;  // long IK solves stop inside the frame
  // Both outputs or neither, checked before any work.
  OutputSet outputs;
  for (const std::string& input : {a.bvh, a.map, a.rig, a.rig_map}) outputs.AddInput(input);
  AtomicFile* clip = outputs.AddFile(a.clip, "--clip");
  AtomicFile* out = outputs.AddFile(a.out, "--out");
  if (Status s = outputs.Open(); !s.ok()) return Fail(s);
  auto rig = rig::LoadRigJson(a.rig);
  if (!rig.ok()) return Fail(rig.status());
  auto map = rig::LoadBoneMapJson(a.rig_map);
  if (!map.ok()) return Fail(map.status());
  auto result = pipeline::RunRoundtrip(o, *rig, *map);
  // Ctrl-C or SIGTERM stop the rendering or the capture between frames; nothing is written then
  // (the rendering folder is removed, the outputs abandoned).
  if (Interrupted() || result.status().code() == StatusCode::kCancelled) {
    std::fprintf(stderr, "\ngeomocap roundtrip: interrupted; no output written\n");
    return kExitInterrupted;
  }
  if (!result.ok()) return Fail(result.status());
  for (const std::string& warning : result->warnings) std::fprintf(stderr, "roundtrip: warning: %s\n", warning.c_str());
  if (!a.clip.empty()) {
    // As `geomocap capture -o` writes it with its default target.
    const Status s = exporters::StreamBvh(result->clip, PresetBvhOptions(*exporters::FindTargetPreset("blender"), *map),
                                          [&](std::string_view bytes) { clip->Write(bytes); });
    if (!s.ok()) return Fail(s);
  }
  const std::string text = a.format == "json" ? pipeline::FormatRoundtripJson(*result, title) : pipeline::FormatRoundtripMarkdown(*result, title);
  if (out == nullptr) {
    std::fputs(text.c_str(), stdout);
  } else {
    out->Write(text);
  }
  if (Status s = outputs.Commit(); !s.ok()) return Fail(s);
  return kExitOk;
}

}  // namespace

void AddRoundtripCommand(CLI::App& app, Runner* runner) {
  auto a = std::make_shared<RoundtripArgs>();
  CLI::App* cmd = app.add_subcommand("roundtrip", "Render a motion to synthetic video, capture it back, and report the errors");
  cmd->add_option("--motion", a->motion, "A procedural motion: dodge, ballet, wave, jumping_jacks, walk, wheelchair");
  cmd->add_option("--bvh", a->bvh, "Your BVH clip (needs --map)");
  cmd->add_option("--map", a->map, "The clip's bone map (rigs/maps/*.json)");
  cmd->add_flag("--side", a->side, "Also render and capture the lateral view: 3D from two views");
  cmd->add_option("--size", a->size, "Video size WxH")->capture_default_str();
  cmd->add_option("--frames", a->frames, "Frames to render (0: the whole clip)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-frames", a->max_frames, "Cap on the frame count (0: none)")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--fps", a->fps, "Frame rate of the video")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--height", a->height_m, "The rendered subject's height, metres")->check(CLI::Range(0.5, 2.5))->capture_default_str();
  cmd->add_option("--smooth", a->smooth, "Smoothing of the captured clip: off, low, medium, high")
      ->check(CLI::IsMember({"off", "low", "medium", "high"}))
      ->capture_default_str();
  cmd->add_option("--keep", a->keep, "Render into this folder and keep it (video, masks, truth)");
  cmd->add_option("--format", a->format, "md (tables) or json")->check(CLI::IsMember({"md", "json"}))->capture_default_str();
  cmd->add_option("--out", a->out, "Write the tables to this file instead of stdout");
  cmd->add_option("--clip", a->clip,
                  "Also write the captured clip (no foot lock) as BVH, as geomocap capture -o writes it from the rendered video with its defaults");
  cmd->add_option("--sequence", a->sequence,
                  "A benchmark manifest of one sequence (bench/sequences_hard/*.json): its motion, camera, body and clothing")
      ->check(CLI::ExistingFile);
  cmd->add_option("--yaw", a->yaw_deg, "Camera turned about the subject, degrees (> 0 toward its left)")->check(CLI::Range(-180.0, 180.0));
  cmd->add_option("--pitch", a->pitch_deg, "Camera tilt, degrees (> 0 looks down)")->check(CLI::Range(-80.0, 80.0));
  cmd->add_option("--body", a->body, "Body shape: average, thin, broad, child")
      ->check(CLI::IsMember({"average", "thin", "broad", "child"}))
      ->capture_default_str();
  cmd->add_option("--clothing", a->clothing, "Clothing: tight, loose, skirt")->check(CLI::IsMember({"tight", "loose", "skirt"}))->capture_default_str();
  cmd->add_option("--start-frame", a->start_frame, "Output frames skipped at the motion's start")->check(CLI::NonNegativeNumber);
  cmd->add_option("--fit", a->fit, "How the rig is fitted: images (labels and silhouettes in each view) or points (the fused 3D points)")
      ->check(CLI::IsMember({"images", "points"}))
      ->capture_default_str();
  cmd->add_option("--labels", a->labels,
                  "The labels the fit is given: tracked (as capture), truth (the rendered tips where visible) or truth-all (every tip): the fit's own share of the error")
      ->check(CLI::IsMember({"tracked", "truth", "truth-all"}))
      ->capture_default_str();
  cmd->add_option("--ik-iterations", a->ik_iterations, "Most solver iterations a frame (speed against accuracy; default: the fit's)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--rig", a->rig, "Rig definition posed by IK")->capture_default_str();
  cmd->add_option("--rig-map", a->rig_map, "The rig's bone map")->capture_default_str();
  cmd->callback([a, runner] { *runner = [a] { return RunRoundtrip(*a); }; });
}

}  // namespace geomocap::cli
