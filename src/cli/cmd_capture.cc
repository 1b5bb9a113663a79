// geomocap capture: a video of a person (and optionally a second, lateral one) -> a clean BVH
// clip and a GLB avatar, with an overlay video, a contact sheet and a per-frame report. The
// session is pipeline::Capture (one pass over the video, frame by frame); this file parses the
// command line, opens every output before the work, writes the clip, and commits the outputs
// at the end, all or none.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture_command.h"
#include "common.h"
#include "output_set.h"
#include "capture_scene.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/core/progress.h"
#include "geomocap/exporters/confidence_csv.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/media/video.h"
#include "geomocap/pipeline/capture_overlay.h"
#include "geomocap/pipeline/capture_session.h"
#include "geomocap/pipeline/retarget_files.h"
#include "geomocap/pipeline/track_labeller.h"
#include "geomocap/synth/contact_sheet.h"
#include "interrupt.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

int Fail(const CaptureConsole& console, const Status& s) {
  if (console.error != nullptr) *console.error = CutMessage(s.message());
  return cli::Fail("capture", s, console.out);
}
// A command line that cannot work, whatever the files hold.
int Usage(const CaptureConsole& console, const Status& s) {
  if (console.error != nullptr) *console.error = CutMessage(s.message());
  return cli::Usage("capture", s, console.out);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

Status CheckUsage(const CaptureArgs& args) {
  if (!args.background.empty() && args.background_frames > 0) {
    return InvalidArgumentError("--background and --background-frames: give one way to know the empty scene");
  }
  if (args.bvh.empty() && args.glb.empty() && args.fbx.empty() && args.dae.empty()) {
    return InvalidArgumentError("nothing to write: give -o OUT.bvh, --glb OUT.glb, --fbx OUT.fbx and/or --dae OUT.dae");
  }
  if (!args.bvh.empty() && Lower(fs::path(args.bvh).extension().string()) != ".bvh") {
    return InvalidArgumentError("-o " + args.bvh + ": the name must end in .bvh");
  }
  if (!args.glb.empty() && Lower(fs::path(args.glb).extension().string()) != ".glb") {
    return InvalidArgumentError("--glb " + args.glb + ": the name must end in .glb");
  }
  if (exporters::FindTargetPreset(args.target) == nullptr && !fs::exists(args.target)) {
    return InvalidArgumentError("--target '" + args.target + "': neither a preset (" + exporters::TargetPresetNames() +
                                ") nor a rig file that exists");
  }
  return SceneOutputs::CheckUsage(args, exporters::FindTargetPreset(args.target) == nullptr);
}

// Where the clip goes: a preset of our rig's BVH, or a rig file the clip is retargeted onto.
struct Target {
  const exporters::TargetPreset* preset = nullptr;
  std::optional<pipeline::CharacterFile> rig;
};

StatusOr<Target> LoadTarget(const CaptureArgs& args) {
  Target t;
  t.preset = exporters::FindTargetPreset(args.target);
  if (t.preset != nullptr) return t;
  GEOMOCAP_ASSIGN_OR_RETURN(t.rig, pipeline::LoadCharacterFile(args.target, args.target_map));
  if (!args.glb.empty() && !t.rig->gltf) {
    return InvalidArgumentError("--glb with --target " + args.target +
                                ": a GLB of a retargeted clip is the target avatar itself, so the target must be a .glb/.gltf/.vrm");
  }
  return t;
}

StatusOr<pipeline::CaptureOptions> OptionsFromArgs(const CaptureArgs& args) {
  pipeline::CaptureOptions options;
  if (!segment::ParseMethod(args.method, &options.segment.method)) return InvalidArgumentError("--method: unknown '" + args.method + "'");
  options.segment.background_frames = args.learn_frames;
  GEOMOCAP_ASSIGN_OR_RETURN(options.track.front.tracker.profile, pipeline::FindProfile(args.profile, args.profiles_dir));
  GEOMOCAP_ASSIGN_OR_RETURN(options.track.side.tracker.profile,
                            pipeline::FindProfile(args.side_profile.empty() ? args.profile : args.side_profile, args.profiles_dir));
  ApplyTrackerFlags(args.label, &options.track.front.tracker);
  ApplyTrackerFlags(args.label, &options.track.side.tracker);
  options.pose.height_m = args.height_m;
  if (!pipeline::ParsePoseFit(args.fit, &options.pose.fit)) return InvalidArgumentError("--fit: unknown '" + args.fit + "'");
  if (args.ik_iterations > 0) options.pose.solver.max_iterations = options.pose.body_fit.max_iterations = args.ik_iterations;
  return options;
}

Status CleanupFromArgs(const CaptureArgs& args, double fps, pipeline::CleanupOptions* o) {
  o->foot_lock = args.foot_lock == "always" ? pipeline::FootLockMode::kAlways
                 : args.foot_lock == "never" ? pipeline::FootLockMode::kNever
                                             : pipeline::FootLockMode::kAuto;
  pipeline::SmoothLevel level;
  if (!pipeline::ParseSmoothLevel(args.smooth, &level)) {
    return InvalidArgumentError("--smooth: expected off, low, medium or high, not '" + args.smooth + "'");
  }
  pipeline::SetSmoothing(level, args.smoother == "one-euro" ? pipeline::Smoother::kOneEuro : pipeline::Smoother::kButterworth, fps, o);
  return Status::Ok();
}

// A view's plate of the empty scene; none when `path` is empty.
Status ReadPlate(const std::string& path, pipeline::CaptureView* view) {
  if (path.empty()) return Status::Ok();
  view->plate = cv::imread(path, cv::IMREAD_COLOR);
  view->plate_name = path;
  if (view->plate.empty()) return DataError("background '" + path + "': not a readable image file");
  return Status::Ok();
}

// Every output, checked and opened before any work (a bad path, an output that is an input or
// a device, fails at once) and committed at the end, all or none (OutputSet).
struct Outputs {
  OutputSet set;
  AtomicFile *bvh = nullptr, *glb = nullptr, *confidence = nullptr, *report = nullptr;
  // A retargeted clip's files: written by pipeline::WriteRetargeted into the set's temporaries.
  ExternalOutput *retargeted_bvh = nullptr, *retargeted_glb = nullptr;
  media::VideoWriter* overlay = nullptr;
  ExternalOutput* contact_sheet = nullptr;
  SceneOutputs scenes;  // --fbx, --dae

  Status Open(const CaptureArgs& args, bool retarget, cv::Size size, double fps) {
    for (const std::string& input : {args.input, args.side, args.background, args.side_background, args.target, args.target_map, args.rig,
                                     args.rig_map, args.profile, args.side_profile}) {
      set.AddInput(input);
    }
    if (retarget) {
      retargeted_bvh = set.AddExternal(args.bvh, "-o");
      retargeted_glb = set.AddExternal(args.glb, "--glb");
    } else {
      bvh = set.AddFile(args.bvh, "-o");
      glb = set.AddFile(args.glb, "--glb");
    }
    confidence = set.AddFile(args.confidence, "--confidence");
    report = set.AddFile(args.report, "--report");
    overlay = set.AddVideo(args.overlay, "--overlay");
    contact_sheet = set.AddExternal(args.contact_sheet, "--contact-sheet");
    scenes.Add(args, &set);
    GEOMOCAP_RETURN_IF_ERROR(set.Open());
    if (overlay == nullptr) return Status::Ok();
    media::VideoWriterOptions vo;
    vo.fps = fps;
    return overlay->Open(args.overlay, size, vo);
  }

  // The contact sheet made from its thumbnails, then every output into place, all or none.
  Status Commit(const std::vector<synth::ContactSheetFrame>& sheet) {
    if (contact_sheet != nullptr && !sheet.empty()) {
      auto picture = synth::MakeContactSheet(sheet, synth::ContactSheetOptions{.columns = 4, .thumb_width = 240});
      if (!picture.ok()) return picture.status();
      GEOMOCAP_RETURN_IF_ERROR(NamingDestination(media::WriteImageAtomically(contact_sheet->temp, *picture), *contact_sheet));
      contact_sheet->written = true;
    }
    return set.Commit();
  }
};

// The command's share of each frame: the overlay video, the contact sheet's thumbnails (8 key
// frames, spread over the video when its length is known), the progress line.
class CommandSink : public pipeline::CaptureSink {
 public:
  CommandSink(media::VideoWriter* overlay, bool sheet, long expected, Progress* progress)
      : overlay_(overlay), progress_(progress) {
    if (sheet) sheet_frames_ = synth::KeyFrames(static_cast<int>(std::max(1L, expected)), 8);
  }

  Status OnFrame(const pipeline::CaptureFrame& f) override {
    const bool want_sheet = std::find(sheet_frames_.begin(), sheet_frames_.end(), static_cast<int>(f.position)) != sheet_frames_.end();
    const bool overlay = overlay_ != nullptr && overlay_->is_open();
    if (overlay || want_sheet) {
      f.front->copyTo(picture_);
      pipeline::DrawCaptureOverlay(*f.runner, f.poses.empty() ? nullptr : &f.poses.back(), *f.quality, &projection_, &picture_);
      if (overlay) GEOMOCAP_RETURN_IF_ERROR(overlay_->Write(picture_));
      if (want_sheet) {
        synth::ContactSheetFrame thumb;
        const double k = std::min(1.0, 320.0 / picture_.cols);  // kept small: the sheet needs no more
        cv::resize(picture_, thumb.image, cv::Size(), k, k, cv::INTER_AREA);
        thumb.frame = f.frame;
        sheet_.push_back(std::move(thumb));
      }
    }
    frames_ = f.position + 1;
    progress_->Update(frames_);
    return Status::Ok();
  }

  long frames() const { return frames_; }
  const std::vector<synth::ContactSheetFrame>& sheet() const { return sheet_; }

 private:
  media::VideoWriter* overlay_;  // null: no overlay video
  Progress* progress_;
  std::vector<int> sheet_frames_;
  std::vector<synth::ContactSheetFrame> sheet_;
  pipeline::OverlayProjection projection_;
  cv::Mat picture_;
  long frames_ = 0;
};

// The clip into the opened outputs: streamed in a preset's axes and names (an hour's text is
// never whole in memory), or retargeted onto a rig file; its confidence and the report.
Status WriteClip(const CaptureArgs& args, const Target& target, const rig::BoneMap& map, const pipeline::CaptureResult& r,
                 Outputs* out) {
  const rig::Clip& clip = r.clip;
  if (target.rig) {
    pipeline::CharacterFile source;
    source.path = args.input;
    source.character = r.character;
    source.clip = clip;
    source.animated = true;
    pipeline::RetargetFilesOptions ro;
    ro.animation_name = "capture";
    // The clip's feet are already locked and its ground found: retargeting keeps them there.
    for (ExternalOutput* file : {out->retargeted_bvh, out->retargeted_glb}) {
      if (file == nullptr) continue;
      GEOMOCAP_RETURN_IF_ERROR(NamingDestination(pipeline::WriteRetargeted(source, *target.rig, file->temp, ro), *file));
      file->written = true;
    }
  } else {
    if (!args.bvh.empty()) {
      exporters::BvhExportOptions bvh = PresetBvhOptions(*target.preset, map);
      bvh.tpose_first_frame = args.tpose;
      GEOMOCAP_RETURN_IF_ERROR(exporters::StreamBvh(clip, bvh, [&](std::string_view b) { out->bvh->Write(b); }));
    }
    GEOMOCAP_RETURN_IF_ERROR(out->scenes.Write(*target.preset, map, clip));
    if (!args.glb.empty()) {
      exporters::GltfExportOptions gltf;
      gltf.map = &map;
      GEOMOCAP_RETURN_IF_ERROR(exporters::StreamGlb(clip, gltf, [&](std::string_view b) { out->glb->Write(b); }));
    }
  }
  if (!args.confidence.empty()) {
    GEOMOCAP_ASSIGN_OR_RETURN(const std::string csv, exporters::FormatConfidenceCsv(clip, exporters::ExportJointNames(
                                                                                             clip.skeleton, exporters::GltfExportOptions{}.names, &map, true)));
    out->confidence->Write(csv);
  }
  if (!args.report.empty()) pipeline::StreamCaptureReportJson(r.summary, [&](std::string_view b) { out->report->Write(b); });
  return Status::Ok();
}

// The quality summary, printed even with --quiet when something went wrong (a bad frame is
// never hidden), and what was written.
void PrintSummary(const CaptureArgs& args, const pipeline::CaptureSummary& summary, bool retargeted, std::FILE* out) {
  const std::string text = pipeline::FormatCaptureSummary(summary);
  if (!args.quiet || summary.lost_frames() > 0 || summary.merged_frames() > 0 || !summary.warnings.empty()) std::fputs(text.c_str(), out);
  if (args.quiet) return;
  std::string written;
  for (const std::string& path : {args.bvh, args.glb, args.fbx, args.dae, args.confidence, args.overlay, args.contact_sheet, args.report}) {
    if (!path.empty()) written += (written.empty() ? "" : ", ") + path;
  }
  std::fprintf(out, "capture: %s at %.3g fps, %.2f m tall -> %s\n", retargeted ? ("retargeted onto " + args.target).c_str() : args.target.c_str(),
               summary.fps, args.height_m, written.c_str());
  std::fputs(FormatCaptureOutputs(summary.outputs, summary.fps).c_str(), out);
}

}  // namespace

exporters::BvhExportOptions PresetBvhOptions(const exporters::TargetPreset& preset, const rig::BoneMap& map) {
  exporters::BvhExportOptions bvh;
  exporters::ApplyPreset(preset, &bvh);  // axes, names, and the three preset's zero root OFFSET
  bvh.map = &map;
  return bvh;
}

int RunCapture(const CaptureArgs& args, const CaptureConsole& console) {
  if (Status s = CheckUsage(args); !s.ok()) return Usage(console, s);
  auto target = LoadTarget(args);
  if (!target.ok()) return Fail(console, target.status());
  auto options = OptionsFromArgs(args);
  if (!options.ok()) return Fail(console, options.status());
  auto rig = rig::LoadRigJson(args.rig);
  if (!rig.ok()) return Fail(console, rig.status());
  auto map = rig::LoadBoneMapJson(args.rig_map);
  if (!map.ok()) return Fail(console, map.status());

  // Inputs, then every output opened before any work.
  media::FrameSourceOptions so;
  so.prefetch = 2;  // decoding overlaps the capture's work on the second core
  std::unique_ptr<media::FrameSource> sources[2];
  for (int v = 0; v < (args.side.empty() ? 1 : 2); ++v) {
    auto opened = media::FrameSource::Open(v == 0 ? args.input : args.side, so);
    if (!opened.ok()) return Fail(console, opened.status());
    sources[v] = std::move(*opened);
  }
  for (int v = 0; v < (args.side.empty() ? 1 : 2); ++v) {
    if (Status s = CheckFrameSize("video '" + (v == 0 ? args.input : args.side) + "'", sources[v]->info().size); !s.ok()) return Fail(console, s);
  }
  const media::FrameSourceInfo& info = sources[0]->info();
  pipeline::CaptureJob job;
  job.front.source = sources[0].get();
  job.front.name = args.input;
  job.side.source = sources[1].get();  // null: one camera
  job.side.name = args.side;
  job.background.empty_frames = args.background_frames;
  job.background.learn_frames = args.learn_frames;
  job.rig = &*rig;
  job.map = &*map;
  job.options = std::move(*options);
  job.fps = pipeline::CaptureFps(args.fps, info);
  job.cancelled = console.cancelled;
  job.options.pose.solver.cancelled = console.cancelled;  // long IK solves stop inside the frame
  if (Status s = CleanupFromArgs(args, job.fps, &job.cleanup); !s.ok()) return Fail(console, s);
  Outputs outputs;
  if (Status s = outputs.Open(args, target->rig.has_value(), info.size, job.fps); !s.ok()) return Fail(console, s);
  if (Status s = ReadPlate(args.background, &job.front); !s.ok()) return Fail(console, s);
  if (Status s = ReadPlate(sources[1] ? args.side_background : "", &job.side); !s.ok()) return Fail(console, s);

  const long expected = info.frame_count > 0 ? info.frame_count - args.background_frames : 0;
  Progress progress("capture", expected, args.quiet, console.out);
  CommandSink sink(outputs.overlay, !args.contact_sheet.empty(), expected, &progress);
  pipeline::CaptureResult result;
  if (Status s = pipeline::Capture(job, &sink, &result); !s.ok()) {
    if (s.code() == StatusCode::kCancelled) {
      std::fprintf(console.out, "\ngeomocap capture: interrupted after %ld frames; no output written\n", sink.frames());
      return kExitInterrupted;
    }
    const long frames = static_cast<long>(result.summary.frames.size());
    Fail(console, s);
    if (frames > 0 && result.summary.lost_frames() == frames) {
      std::fprintf(console.out, "geomocap capture: give a plate of the empty scene (--background PLATE) or say how many first frames show it (--background-frames N)\n");
    }
    return kExitFailure;
  }
  result.summary.outputs = DescribeCaptureOutputs(args, target->preset);
  if (Status s = WriteClip(args, *target, *map, result, &outputs); !s.ok()) return Fail(console, s);
  // A signal during the writing still means no output: the uncommitted files remove their
  // temporaries.
  if (console.cancelled && console.cancelled()) {
    std::fprintf(console.out, "\ngeomocap capture: interrupted; no output written\n");
    return kExitInterrupted;
  }
  if (Status s = outputs.Commit(sink.sheet()); !s.ok()) return Fail(console, s);
  progress.Finish(sink.frames());
  PrintSummary(args, result.summary, target->rig.has_value(), console.out);
  return kExitOk;
}

void AddCaptureOptions(CLI::App* cmd, CaptureArgs* a) {
  cmd->add_option("input", a->input, "The video (mp4, avi, mkv, webm), a folder or glob of images, or a camera index")->required();
  cmd->add_option("--side", a->side, "A second, lateral video of the same take (camera on the subject's left), frame for frame: 3D from two views");
  cmd->add_option("-o,--out", a->bvh, "The BVH clip to write");
  cmd->add_option("--glb", a->glb, "The GLB to write: a skinned body playing the clip (any glTF viewer)");
  cmd->add_option("--fbx", a->fbx, "Binary FBX 7.4 to write: the skinned body and the clip, Y up, in the --target preset's unit, its timeline at the clip's rate");
  cmd->add_option("--dae", a->dae, "Collada to write: the skinned body and the clip, Y up, metres");
  cmd->add_flag("--tpose", a->tpose, "The BVH's frame 0 is the rest T-pose (for characterisation tools: MotionBuilder, retargeters)");
  cmd->add_option("--confidence", a->confidence, "Per-joint, per-frame confidence CSV (also in the GLB's extras)");
  cmd->add_option("--overlay", a->overlay, "A video of the input with the outline, the labelled points and the fitted skeleton (.mp4 .avi .mkv)");
  cmd->add_option("--contact-sheet", a->contact_sheet, "A PNG of 8 key frames of the overlay");
  cmd->add_option("--report", a->report, "JSON: per-frame quality flags (silhouette lost or merged, extremity inferred) and the clean-up's figures");
  cmd->add_option("--profile", a->profile, "Tracking profile: biped_standing, wheelchair, tennis or a JSON file")->capture_default_str();
  cmd->add_option("--side-profile", a->side_profile, "The side view's profile (default: --profile)");
  AddTrackerFlags(cmd, &a->label);
  cmd->add_option("--height", a->height_m, "The subject's height, metres: the clip's scale")->check(CLI::Range(0.3, 3.0))->capture_default_str();
  cmd->add_option("--fps", a->fps, "The clip's frame rate (default: the video's, else 30)")->check(CLI::PositiveNumber);
  cmd->add_option("--target", a->target,
                  "Where the clip goes: a preset (" + exporters::TargetPresetNames() +
                      ": our rig, upright and facing the tool's forward), or a rig file to retarget onto (.bvh .glb .gltf .vrm .fbx .dae)")
      ->capture_default_str();
  cmd->add_option("--target-map", a->target_map, "The target rig file's bone map (rigs/maps/*.json) or auto")->capture_default_str();
  cmd->add_option("--foot-lock", a->foot_lock, "Pin the feet during their contacts: never (measured best on tracked clips), auto (when they slide more than 1 cm a contact), always")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();
  cmd->add_option("--smooth", a->smooth, "Smoothing: off, low, medium or high (Butterworth cut-off 10, 6, 3 Hz; One Euro 3, 1.5, 0.7 Hz)")
      ->check(CLI::IsMember({"off", "low", "medium", "high"}))
      ->capture_default_str();
  cmd->add_option("--smoother", a->smoother, "butterworth (zero lag, offline) or one-euro (causal, as live)")
      ->check(CLI::IsMember({"butterworth", "one-euro"}))
      ->capture_default_str();
  cmd->add_option("--method", a->method, "Segmentation: gauss (a Gaussian per pixel, colour and texture, hysteresis), wht (Walsh-Hadamard blocks), naive, mog2 or knn")
      ->check(CLI::IsMember({"gauss", "wht", "naive", "mog2", "knn"}))
      ->capture_default_str();
  cmd->add_option("--background", a->background, "A plate of the empty scene (front view)");
  cmd->add_option("--side-background", a->side_background, "A plate of the empty scene (side view)");
  auto* bf = cmd->add_option("--background-frames", a->background_frames,
                             "The video's first N frames show the empty scene: the background, not captured");
  bf->check(CLI::Range(1, 10000));
  cmd->add_option("--learn-frames", a->learn_frames,
                  "Without a plate or --background-frames: the background is the median of this many first frames (the person must move)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--ik-iterations", a->ik_iterations, "Most IK solver iterations a frame (default: the fit's, 10 for images, 20 for points)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--fit", a->fit, "How the rig is fitted: images (labels and silhouettes in each view) or points (the fused 3D points)")
      ->check(CLI::IsMember({"images", "points"}))
      ->capture_default_str();
  cmd->add_option("--rig", a->rig, "Rig definition posed by IK")->capture_default_str();
  cmd->add_option("--rig-map", a->rig_map, "The rig's bone map")->capture_default_str();
  cmd->add_flag("-q,--quiet", a->quiet, "No progress or summary on stderr (bad frames are still reported)");
}

StatusOr<CaptureArgs> ParseCaptureArgs(const std::vector<std::string>& tokens) {
  CLI::App app("geomocap capture", "capture");
  CaptureArgs args;
  AddCaptureOptions(&app, &args);
  std::vector<std::string> reversed(tokens.rbegin(), tokens.rend());  // CLI11 takes them last first
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return InvalidArgumentError(e.what());
  }
  return args;
}

void AddCaptureCommand(CLI::App& app, Runner* runner) {
  auto a = std::make_shared<CaptureArgs>();
  CLI::App* cmd = app.add_subcommand("capture", "Video of a person -> BVH clip and GLB avatar (the whole pipeline)");
  AddCaptureOptions(cmd, a.get());
  cmd->callback([a, runner] {
    *runner = [a] {
      CaptureConsole console;
      console.cancelled = [] { return Interrupted(); };
      return RunCapture(*a, console);
    };
  });
}

}  // namespace geomocap::cli
