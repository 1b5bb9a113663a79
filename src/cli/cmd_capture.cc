// geomocap capture: a video of a person (and optionally a second, lateral one) -> a clean BVH
// clip and a GLB avatar, with an overlay video, a contact sheet and a per-frame report. One
// pass over the video, frame by frame; the outputs are written atomically at the end, all or
// none.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/core/progress.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/confidence_csv.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/media/video.h"
#include "geomocap/pipeline/capture.h"
#include "geomocap/pipeline/capture_overlay.h"
#include "geomocap/pipeline/retarget_files.h"
#include "geomocap/synth/contact_sheet.h"
#include "interrupt.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

struct CaptureArgs {
  std::string input, side;
  std::string profile = "biped_standing", side_profile;
  std::string profiles_dir = DefaultProfilesDir();
  double height_m = 1.75;
  double fps = 0;  // 0: the video's
  std::string target = "blender";
  std::string target_map = "auto";
  std::string foot_lock = "never";  // pipeline::CleanupOptions: measured
  std::string smooth = "medium";
  std::string smoother = "butterworth";
  std::string bvh, glb, confidence, overlay, contact_sheet, report;
  std::string method = "wht";
  std::string background, side_background;
  int background_frames = 0;  // the first N frames show the empty scene
  int learn_frames = segment::SegmentOptions{}.background_frames;
  int ik_iterations = pipeline::Pose3dOptions{}.solver.max_iterations;
  std::string rig = (fs::path(DefaultRigsDir()) / "vitruvian.json").string();
  std::string rig_map = (fs::path(DefaultRigsDir()) / "maps" / "vitruvian.json").string();
  bool quiet = false;
};

int Fail(const Status& s) {
  std::fprintf(stderr, "geomocap capture: error: %s\n", s.message().c_str());
  return kExitFailure;
}

// A command line that cannot work, whatever the files hold.
int Usage(const Status& s) {
  std::fprintf(stderr, "geomocap capture: error: %s\n", s.message().c_str());
  return kExitUsage;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// One view's input and background.
struct View {
  std::unique_ptr<media::FrameSource> source;
  std::vector<cv::Mat> replay;  // frames read to learn the background, captured too
  std::vector<int> replay_index;
  size_t next_replay = 0;

  StatusOr<bool> Next(cv::Mat* frame, int* index) {
    if (next_replay < replay.size()) {
      *frame = replay[next_replay];
      *index = replay_index[next_replay];
      ++next_replay;
      return true;
    }
    return source->Next(frame, index);
  }
};

// The background of `view`: a plate; or the first `empty_frames` frames (the empty scene,
// then not captured); or the median of the first `learn_frames` (a person who moves),
// captured afterwards all the same.
Status SetUpBackground(const std::string& name, const std::string& plate_path, int empty_frames, int learn_frames, int view_index,
                       pipeline::CaptureRunner* runner, View* view) {
  const cv::Size size = view->source->info().size;
  if (!plate_path.empty()) {
    cv::Mat plate = cv::imread(plate_path, cv::IMREAD_COLOR);
    if (plate.empty()) return DataError("background '" + plate_path + "': not a readable image file");
    if (plate.size() != size) {
      return DataError("background '" + plate_path + "': size " + std::to_string(plate.cols) + "x" + std::to_string(plate.rows) +
                       " differs from the video's " + std::to_string(size.width) + "x" + std::to_string(size.height) + " ('" + name + "')");
    }
    return runner->SetBackground(view_index, plate);
  }
  const int n = empty_frames > 0 ? empty_frames : learn_frames;
  std::vector<cv::Mat> frames;
  std::vector<int> indices;
  for (int k = 0; k < n; ++k) {
    cv::Mat f;
    int index = 0;
    auto more = view->source->Next(&f, &index);
    if (!more.ok()) return more.status();
    if (!*more) break;
    frames.push_back(f.clone());
    indices.push_back(index);
  }
  if (frames.empty()) return DataError("'" + name + "': no frame to learn the background from");
  if (empty_frames > 0 && static_cast<int>(frames.size()) < empty_frames) {
    return DataError("'" + name + "': --background-frames " + std::to_string(empty_frames) + " but the video has only " +
                     std::to_string(frames.size()) + " frames");
  }
  GEOMOCAP_RETURN_IF_ERROR(runner->LearnBackground(view_index, frames));
  if (empty_frames == 0) {
    view->replay = std::move(frames);
    view->replay_index = std::move(indices);
  }
  return Status::Ok();
}

// Butterworth cut-off and One Euro minimum cut-off per --smooth level, Hz.
struct SmoothLevel {
  const char* name;
  double butterworth_hz, one_euro_min_hz;
};
constexpr SmoothLevel kSmoothLevels[] = {{"low", 10.0, 3.0}, {"medium", 6.0, 1.5}, {"high", 3.0, 0.7}};

Status CleanupFromArgs(const CaptureArgs& args, double fps, pipeline::CleanupOptions* o) {
  o->foot_lock = args.foot_lock == "always" ? pipeline::FootLockMode::kAlways
                 : args.foot_lock == "never" ? pipeline::FootLockMode::kNever
                                             : pipeline::FootLockMode::kAuto;
  if (args.smooth == "off") {
    o->smoother = pipeline::Smoother::kNone;
    return Status::Ok();
  }
  o->smoother = args.smoother == "one-euro" ? pipeline::Smoother::kOneEuro : pipeline::Smoother::kButterworth;
  for (const SmoothLevel& l : kSmoothLevels) {
    if (args.smooth != l.name) continue;
    // A slow video cannot hold the level's cut-off: 40 % of the frame rate at most.
    o->butterworth.cutoff_hz = std::min(l.butterworth_hz, 0.4 * fps);
    o->one_euro.min_cutoff_hz = std::min(l.one_euro_min_hz, 0.4 * fps);
    o->one_euro.d_cutoff_hz = std::min(o->one_euro.d_cutoff_hz, 0.4 * fps);
    return Status::Ok();
  }
  return InvalidArgumentError("--smooth: expected off, low, medium or high, not '" + args.smooth + "'");
}

int RunCapture(const CaptureArgs& args) {
  if (!args.background.empty() && args.background_frames > 0) {
    return Usage(InvalidArgumentError("--background and --background-frames: give one way to know the empty scene"));
  }
  if (args.bvh.empty() && args.glb.empty()) return Usage(InvalidArgumentError("nothing to write: give -o OUT.bvh and/or --glb OUT.glb"));
  if (!args.bvh.empty() && Lower(fs::path(args.bvh).extension().string()) != ".bvh") {
    return Usage(InvalidArgumentError("-o " + args.bvh + ": the name must end in .bvh"));
  }
  if (!args.glb.empty() && Lower(fs::path(args.glb).extension().string()) != ".glb") {
    return Usage(InvalidArgumentError("--glb " + args.glb + ": the name must end in .glb"));
  }
  // The target: a preset of our rig's BVH, or a rig file the clip is retargeted onto.
  const exporters::TargetPreset* preset = exporters::FindTargetPreset(args.target);
  std::optional<pipeline::CharacterFile> target_rig;
  if (preset == nullptr) {
    if (!fs::exists(args.target)) {
      return Usage(InvalidArgumentError("--target '" + args.target + "': neither a preset (" + exporters::TargetPresetNames() +
                                       ") nor a rig file that exists"));
    }
    auto loaded = pipeline::LoadCharacterFile(args.target, args.target_map);
    if (!loaded.ok()) return Fail(loaded.status());
    target_rig = std::move(*loaded);
    if (!args.glb.empty() && !target_rig->gltf) {
      return Fail(InvalidArgumentError("--glb with --target " + args.target + ": a GLB of a retargeted clip is the target avatar itself, so the target must be a .glb/.gltf/.vrm"));
    }
  }

  pipeline::CaptureOptions options;
  if (!segment::ParseMethod(args.method, &options.segment.method)) return Fail(InvalidArgumentError("--method: unknown '" + args.method + "'"));
  options.segment.background_frames = args.learn_frames;
  auto fp = pipeline::FindProfile(args.profile, args.profiles_dir);
  if (!fp.ok()) return Fail(fp.status());
  auto sp = pipeline::FindProfile(args.side_profile.empty() ? args.profile : args.side_profile, args.profiles_dir);
  if (!sp.ok()) return Fail(sp.status());
  options.track.front.tracker.profile = *fp;
  options.track.side.tracker.profile = *sp;
  options.pose.height_m = args.height_m;
  options.pose.solver.max_iterations = args.ik_iterations;
  auto rig = rig::LoadRigJson(args.rig);
  if (!rig.ok()) return Fail(rig.status());
  auto map = rig::LoadBoneMapJson(args.rig_map);
  if (!map.ok()) return Fail(map.status());
  const bool two_views = !args.side.empty();
  auto created = pipeline::CaptureRunner::Create(*rig, *map, options, two_views);
  if (!created.ok()) return Fail(created.status());
  pipeline::CaptureRunner& runner = *created;

  // Inputs, then every output opened before any work: a bad path fails at once.
  media::FrameSourceOptions so;
  so.prefetch = 2;  // decoding overlaps the capture's work on the second core
  View front, side;
  auto opened = media::FrameSource::Open(args.input, so);
  if (!opened.ok()) return Fail(opened.status());
  front.source = std::move(*opened);
  if (two_views) {
    auto s = media::FrameSource::Open(args.side, so);
    if (!s.ok()) return Fail(s.status());
    side.source = std::move(*s);
  }
  const media::FrameSourceInfo& info = front.source->info();
  const double fps = args.fps > 0 ? args.fps : info.fps > 0 ? info.fps : 30.0;
  pipeline::CleanupOptions cleanup;
  if (Status s = CleanupFromArgs(args, fps, &cleanup); !s.ok()) return Fail(s);

  AtomicFile bvh_file, glb_file, confidence_file, report_file;
  for (auto [path, file] : {std::pair{args.bvh, &bvh_file}, {args.glb, &glb_file}, {args.confidence, &confidence_file}, {args.report, &report_file}}) {
    if (path.empty()) continue;
    if (Status s = file->Open(path); !s.ok()) return Fail(s);
  }
  AtomicFile sheet_probe;
  if (!args.contact_sheet.empty()) {
    if (Status s = sheet_probe.Open(args.contact_sheet); !s.ok()) return Fail(s);
    sheet_probe.Abandon();
  }
  media::VideoWriter overlay;
  if (!args.overlay.empty()) {
    media::VideoWriterOptions vo;
    vo.fps = fps;
    if (Status s = overlay.Open(args.overlay, info.size, vo); !s.ok()) return Fail(s);
  }

  if (Status s = SetUpBackground(args.input, args.background, args.background_frames, args.learn_frames, 0, &runner, &front); !s.ok()) return Fail(s);
  if (two_views) {
    if (Status s = SetUpBackground(args.side, args.side_background, args.background_frames, args.learn_frames, 1, &runner, &side); !s.ok()) {
      return Fail(s);
    }
  }

  // The contact sheet's frames, spread over the video when its length is known.
  const long expected = info.frame_count > 0 ? info.frame_count - args.background_frames : 0;
  std::vector<int> sheet_frames = synth::KeyFrames(static_cast<int>(std::max(1L, expected)), 8);
  std::vector<synth::ContactSheetFrame> sheet;

  pipeline::CaptureSummary summary;
  summary.input = args.input;
  summary.side_input = args.side;
  summary.fps = fps;
  // The poses go into the clip as they are solved: an hour's are held once (CaptureClipBuilder).
  pipeline::CaptureClipBuilder clip_builder(runner.poser().skeleton(), 1.0 / fps, options.residual_scale_m);
  // Room for the frames the container announces, within reason (a bad header can announce
  // anything): 2^18 frames is about three hours at 25 fps, some 55 MB of tables.
  const long reserve = std::clamp(expected, 0L, 1L << 18);
  clip_builder.Reserve(reserve);
  summary.frames.reserve(static_cast<size_t>(reserve));
  std::vector<pipeline::PoseFrame> ready;
  pipeline::OverlayProjection projection;
  Progress progress("capture", expected, args.quiet);
  cv::Mat f, s, picture;
  int index = 0, side_index = 0;
  long done = 0;
  for (;;) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ngeomocap capture: interrupted after %ld frames; no output written\n", done);
      return kExitInterrupted;
    }
    auto more = front.Next(&f, &index);
    if (!more.ok()) return Fail(more.status());
    if (!*more) break;
    if (two_views) {
      auto more_side = side.Next(&s, &side_index);
      if (!more_side.ok()) return Fail(more_side.status());
      if (!*more_side) {
        summary.warnings.push_back("the side video '" + args.side + "' ended at frame " + std::to_string(index) +
                                   "; the front video's later frames were not captured");
        break;
      }
    }
    ready.clear();
    pipeline::CaptureFrameQuality quality;
    if (Status st = runner.Push(index, f, two_views ? s : cv::Mat(), &ready, &quality); !st.ok()) {
      return Fail(st.WithContext("'" + args.input + "' frame " + std::to_string(index) + ": "));
    }
    summary.frames.push_back(quality);
    const bool want_sheet = !args.contact_sheet.empty() &&
                            std::find(sheet_frames.begin(), sheet_frames.end(), static_cast<int>(done)) != sheet_frames.end();
    if (overlay.is_open() || want_sheet) {
      f.copyTo(picture);
      pipeline::DrawCaptureOverlay(runner, ready.empty() ? nullptr : &ready.back(), quality, &projection, &picture);
      if (overlay.is_open()) {
        if (Status st = overlay.Write(picture); !st.ok()) return Fail(st);
      }
      if (want_sheet) {
        synth::ContactSheetFrame thumb;
        const double k = std::min(1.0, 320.0 / picture.cols);  // kept small: the sheet needs no more
        cv::resize(picture, thumb.image, cv::Size(), k, k, cv::INTER_AREA);
        thumb.frame = index;
        sheet.push_back(std::move(thumb));
      }
    }
    for (pipeline::PoseFrame& p : ready) clip_builder.Append(std::move(p));
    progress.Update(++done);
  }
  if (done == 0) return Fail(DataError("'" + args.input + "': no frame to capture" + (args.background_frames > 0 ? " after the background frames" : "")));
  ready.clear();
  if (Status st = runner.Finish(&ready); !st.ok()) return Fail(st);
  for (pipeline::PoseFrame& p : ready) clip_builder.Append(std::move(p));
  for (const std::string& w : front.source->warnings()) summary.warnings.push_back(w);
  if (two_views) {
    for (const std::string& w : side.source->warnings()) summary.warnings.push_back(w);
  }
  if (summary.lost_frames() == static_cast<long>(summary.frames.size())) {
    return Fail(DataError("'" + args.input + "': no person was found in any of its " + std::to_string(done) +
                          " frames (is the background right? --background PLATE or --background-frames N)"));
  }

  // A person who walks in late or leaves early: the clip covers the frames that had one (gaps
  // inside stay, flagged, so that clip time is video time).
  {
    const auto& q = summary.frames;
    auto first = std::find_if(q.begin(), q.end(), [](const auto& x) { return !x.lost(); });
    auto last = std::find_if(q.rbegin(), q.rend(), [](const auto& x) { return !x.lost(); });
    const int begin = first->frame, end = last->frame;
    if (begin != q.front().frame || end != q.back().frame) {
      summary.warnings.push_back("no person in frames " + (begin != q.front().frame ? std::to_string(q.front().frame) + "-" + std::to_string(begin - 1) : "") +
                                 (begin != q.front().frame && end != q.back().frame ? " and " : "") +
                                 (end != q.back().frame ? std::to_string(end + 1) + "-" + std::to_string(q.back().frame) : "") +
                                 ": the clip covers frames " + std::to_string(begin) + "-" + std::to_string(end));
      clip_builder.KeepFrames(begin, end);
    }
  }

  // The clip, cleaned up, on our rig; then retargeted when the target is a rig file.
  const pipeline::Pose3dRunner& poser = runner.poser();
  rig::Clip clip = clip_builder.Release();
  auto character = retarget::MakeCharacter(clip.skeleton, rig::RestPose(clip.skeleton), *map);
  if (!character.ok()) return Fail(character.status());
  if (Status st = pipeline::CleanUpClip(*character, poser.limits(), cleanup, &clip, &summary.cleanup); !st.ok()) return Fail(st);

  if (target_rig) {
    pipeline::CharacterFile source;
    source.path = args.input;
    source.character = *character;
    source.clip = clip;
    source.animated = true;
    pipeline::RetargetFilesOptions ro;
    ro.animation_name = "capture";
    // The clip's feet are already locked and its ground found: retargeting keeps them there.
    bvh_file.Abandon();
    glb_file.Abandon();
    std::vector<std::string> written;
    for (const std::string& out : {args.bvh, args.glb}) {
      if (out.empty()) continue;
      if (Status st = pipeline::WriteRetargeted(source, *target_rig, out, ro); !st.ok()) {
        for (const std::string& w : written) fs::remove(w);
        return Fail(st);
      }
      written.push_back(out);
    }
  } else {
    exporters::BvhExportOptions bvh;
    exporters::ApplyPreset(*preset, &bvh);
    bvh.map = &*map;
    // Streamed into the files: an hour's text is never whole in memory.
    if (!args.bvh.empty()) {
      if (Status st = exporters::StreamBvh(clip, bvh, [&](std::string_view bytes) { bvh_file.Write(bytes); }); !st.ok()) return Fail(st);
    }
    if (!args.glb.empty()) {
      exporters::GltfExportOptions gltf;
      gltf.map = &*map;
      if (Status st = exporters::StreamGlb(clip, gltf, [&](std::string_view bytes) { glb_file.Write(bytes); }); !st.ok()) return Fail(st);
    }
  }
  if (!args.confidence.empty()) {
    auto csv = exporters::FormatConfidenceCsv(clip, exporters::ExportJointNames(clip.skeleton, exporters::GltfExportOptions{}.names, &*map, true));
    if (!csv.ok()) return Fail(csv.status());
    confidence_file.Write(*csv);
  }
  if (!args.report.empty()) pipeline::StreamCaptureReportJson(summary, [&](std::string_view bytes) { report_file.Write(bytes); });

  // A signal during the clean-up or the writing still means no output: the uncommitted files
  // remove their temporaries, and a retargeted clip already in place goes too.
  if (Interrupted()) {
    std::error_code ec;
    if (target_rig) {
      for (const std::string& p : {args.bvh, args.glb}) {
        if (!p.empty()) fs::remove(p, ec);
      }
    }
    std::fprintf(stderr, "\ngeomocap capture: interrupted; no output written\n");
    return kExitInterrupted;
  }

  // Every output or none.
  std::vector<fs::path> committed;
  auto undo = [&] {
    for (const fs::path& p : committed) fs::remove(p);
    if (target_rig) {
      for (const std::string& p : {args.bvh, args.glb}) {
        if (!p.empty()) fs::remove(p);
      }
    }
  };
  std::vector<AtomicFile*> files = {&confidence_file, &report_file};
  if (!target_rig) files.insert(files.begin(), {&bvh_file, &glb_file});  // else written by the retargeting already
  for (AtomicFile* file : files) {
    if (file->final_path().empty()) continue;
    if (Status st = file->Commit(); !st.ok()) {
      undo();
      return Fail(st);
    }
    committed.push_back(file->final_path());
  }
  if (overlay.is_open()) {
    if (Status st = overlay.Close(); !st.ok()) {
      undo();
      return Fail(st);
    }
    committed.push_back(args.overlay);
  }
  if (!args.contact_sheet.empty() && !sheet.empty()) {
    auto picture_sheet = synth::MakeContactSheet(sheet, synth::ContactSheetOptions{.columns = 4, .thumb_width = 240});
    Status st = picture_sheet.ok() ? media::WriteImageAtomically(args.contact_sheet, *picture_sheet) : picture_sheet.status();
    if (!st.ok()) {
      undo();
      return Fail(st);
    }
  }
  progress.Finish(done);
  // The quality summary is printed even with --quiet when something went wrong: a bad frame is
  // never hidden.
  const std::string text = pipeline::FormatCaptureSummary(summary);
  if (!args.quiet || summary.lost_frames() > 0 || summary.merged_frames() > 0 || !summary.warnings.empty()) std::fputs(text.c_str(), stderr);
  if (!args.quiet) {
    std::string written;
    for (const std::string& path : {args.bvh, args.glb, args.confidence, args.overlay, args.contact_sheet, args.report}) {
      if (!path.empty()) written += (written.empty() ? "" : ", ") + path;
    }
    std::fprintf(stderr, "capture: %s at %.3g fps, %.2f m tall -> %s\n", target_rig ? ("retargeted onto " + args.target).c_str() : args.target.c_str(),
                 fps, args.height_m, written.c_str());
  }
  return kExitOk;
}

}  // namespace

void AddCaptureCommand(CLI::App& app, Runner* runner) {
  auto a = std::make_shared<CaptureArgs>();
  CLI::App* cmd = app.add_subcommand("capture", "Video of a person -> BVH clip and GLB avatar (the whole pipeline)");
  cmd->add_option("input", a->input, "The video (mp4, avi, mkv, webm), a folder or glob of images, or a camera index")->required();
  cmd->add_option("--side", a->side, "A second, lateral video of the same take (camera on the subject's left), frame for frame: 3D from two views");
  cmd->add_option("-o,--out", a->bvh, "The BVH clip to write");
  cmd->add_option("--glb", a->glb, "The GLB to write: a skinned body playing the clip (any glTF viewer)");
  cmd->add_option("--confidence", a->confidence, "Per-joint, per-frame confidence CSV (also in the GLB's extras)");
  cmd->add_option("--overlay", a->overlay, "A video of the input with the outline, the labelled points and the fitted skeleton (.mp4 .avi .mkv)");
  cmd->add_option("--contact-sheet", a->contact_sheet, "A PNG of 8 key frames of the overlay");
  cmd->add_option("--report", a->report, "JSON: per-frame quality flags (silhouette lost or merged, extremity inferred) and the clean-up's figures");
  cmd->add_option("--profile", a->profile, "Tracking profile: biped_standing, wheelchair, tennis or a JSON file")->capture_default_str();
  cmd->add_option("--side-profile", a->side_profile, "The side view's profile (default: --profile)");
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
  cmd->add_option("--method", a->method, "Segmentation: wht (Walsh-Hadamard blocks), naive, mog2 or knn")
      ->check(CLI::IsMember({"wht", "naive", "mog2", "knn"}))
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
  cmd->add_option("--ik-iterations", a->ik_iterations,
                  "Most IK solver iterations a frame: 8 takes 28 % less time than 20, within a centimetre on the round-trip benchmarks")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--rig", a->rig, "Rig definition posed by IK")->capture_default_str();
  cmd->add_option("--rig-map", a->rig_map, "The rig's bone map")->capture_default_str();
  cmd->add_flag("-q,--quiet", a->quiet, "No progress or summary on stderr (bad frames are still reported)");
  cmd->callback([a, runner] { *runner = [a] { return RunCapture(*a); }; });
}

}  // namespace geomocap::cli
