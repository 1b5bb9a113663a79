// geomocap track: masks -> candidates -> the Bayesian tracker (thesis Chapter 3) -> track CSV
// (DESIGN.md + state), and an optional overlay (silhouette outline, translucent prior maps,
// labelled points) as PNGs in a folder or as one video.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "common.h"
#include "output_set.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/core/progress.h"
#include "geomocap/ik/planar_body.h"
#include "geomocap/io/candidates_csv.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/media/video.h"
#include "geomocap/pipeline/capture_overlay.h"
#include "geomocap/pipeline/pose2d.h"
#include "geomocap/pipeline/track_labeller.h"
#include "interrupt.h"
#include "label_flags.h"
#include "mask_run.h"

#ifndef GEOMOCAP_SOURCE_RIGS_DIR
#define GEOMOCAP_SOURCE_RIGS_DIR "rigs"
#endif
#ifndef GEOMOCAP_INSTALL_RIGS_SUBDIR
#define GEOMOCAP_INSTALL_RIGS_SUBDIR "share/geomocap/rigs"
#endif

namespace geomocap::cli {

std::string DefaultRigsDir() {
  if (const char* env = std::getenv("GEOMOCAP_RIGS_DIR"); env != nullptr && *env != '\0') return env;
  // An installed command finds the data beside it (cmake --install: bin/geomocap and
  // share/geomocap/rigs under one prefix); a build-tree one, in the source tree.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / GEOMOCAP_INSTALL_RIGS_SUBDIR;
    if (std::filesystem::is_regular_file(installed / "vitruvian.json", ec)) return installed.string();
  }
  return GEOMOCAP_SOURCE_RIGS_DIR;
}

std::string DefaultProfilesDir() { return (std::filesystem::path(DefaultRigsDir()) / "profiles").string(); }

namespace {

namespace fs = std::filesystem;

struct TrackArgs {
  std::string masks;
  std::string candidates;
  std::string measures;
  std::string out;
  std::string profile = "biped_standing";
  std::string profiles_dir = DefaultProfilesDir();
  std::string overlay;
  std::string candidates_out;  // the candidates the tracker saw (geomocap eval --oracle)
  float h_fraction = features::ExtractionOptions{}.h_fraction;
  int hold_frames = label::TrackerOptions{}.hold_frames;
  bool no_joined_feet = false;
  bool no_swap_repair = false;
  bool smooth = false;
  bool sequence = false;  // the whole sequence at once (label/sequence.h) instead of frame by frame
  LabelFlags label;
  double fps = 30;
  std::string pose2d;  // the 2D animation model's joints (thesis 4.2.2)
  std::string rig = (fs::path(DefaultRigsDir()) / "vitruvian.json").string();
  std::string rig_map = (fs::path(DefaultRigsDir()) / "maps" / "vitruvian.json").string();
  std::string planar_limits = (fs::path(DefaultRigsDir()) / "limits" / "planar_2d.json").string();
  bool quiet = false;
};

int Fail(const Status& s) { return cli::Fail("track", s); }

bool IsVideoPath(const std::string& p) {
  const std::string ext = fs::path(p).extension().string();
  return ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".webm";
}

// Fig. 3.6: each class's map tinted in its colour, the silhouette outline, the labels (filled
// when tracked, ringed when detected, crossed when inferred) and the noise candidates in grey.
void DrawOverlay(const pipeline::TrackLabeller& t, const label::TrackedFrame& frame, cv::Mat* image) {
  const cv::Mat& sil = t.silhouette();
  const cv::Size size = t.candidates().image_size;
  image->create(size, CV_8UC3);
  image->setTo(cv::Scalar(30, 30, 30));
  if (t.candidates().empty()) return;
  image->setTo(cv::Scalar(120, 120, 120), sil);
  const label::PriorMaps& maps = t.maps();
  if (maps.valid) {
    // Every other pixel is enough to see the maps; the result is upsampled by the blend.
    for (int y = 0; y < size.height; ++y) {
      cv::Vec3b* row = image->ptr<cv::Vec3b>(y);
      for (int x = 0; x < size.width; ++x) {
        double b = 0, g = 0, r = 0;
        const ImagePoint z{static_cast<float>(x), static_cast<float>(y)};
        for (int k = 0; k < label::kNumClasses; ++k) {
          const double p = maps.At(k, z);
          if (p <= 0) continue;
          const cv::Scalar c = pipeline::LabelColour(k);
          b = std::max(b, p * c[0]);
          g = std::max(g, p * c[1]);
          r = std::max(r, p * c[2]);
        }
        cv::Vec3b& px = row[x];
        px[0] = cv::saturate_cast<uchar>(0.55 * px[0] + 0.45 * b);
        px[1] = cv::saturate_cast<uchar>(0.55 * px[1] + 0.45 * g);
        px[2] = cv::saturate_cast<uchar>(0.55 * px[2] + 0.45 * r);
      }
    }
  }
  std::vector<std::vector<cv::Point>> outline{t.candidates().contour};
  cv::polylines(*image, outline, true, cv::Scalar(230, 230, 230), 1, cv::LINE_8);
  for (const Candidate& c : t.observation().candidates) {
    cv::circle(*image, cv::Point(static_cast<int>(c.position.x), static_cast<int>(c.position.y)), 2, cv::Scalar(160, 160, 160),
               cv::FILLED);
  }
  pipeline::DrawTrackedLabels(frame, image);
  char text[64];
  std::snprintf(text, sizeof text, "frame %d", frame.frame);
  cv::putText(*image, text, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

void Count(const label::TrackedFrame& frame, long* detected, long* tracked, long* inferred) {
  for (const label::TrackedLabel& l : frame.labels) {
    *detected += l.state == label::LabelState::kDetected ? 1 : 0;
    *tracked += l.state == label::LabelState::kTracked ? 1 : 0;
    *inferred += l.state == label::LabelState::kInferred ? 1 : 0;
  }
}

void Summary(const TrackArgs& args, size_t frames, const std::string& profile, long tracked, long detected, long inferred,
             long noise) {
  if (args.quiet) return;
  std::fprintf(stderr, "track: %zu frames, profile %s: %ld tracked, %ld detected, %ld inferred labels, %ld noise candidates -> %s\n",
               frames, profile.c_str(), tracked, detected, inferred, noise, args.out.c_str());
}

// From a candidate dump and its measures (geomocap features --measures): no image is read.
int RunTrackFromFiles(const TrackArgs& args, const pipeline::TrackLabelOptions& track_options) {
  const label::TrackerOptions& options = track_options.tracker;
  label::BayesTracker tracker(options);
  if (Status s = tracker.Validate(); !s.ok()) return Fail(s);
  auto observations = pipeline::LoadObservations(args.candidates, args.measures);
  if (!observations.ok()) return Fail(observations.status());
  OutputSet outputs;
  for (const std::string& input : {args.candidates, args.measures, args.profile}) outputs.AddInput(input);
  AtomicFile& csv = *outputs.AddFile(args.out, "--out");
  if (Status s = outputs.Open(); !s.ok()) return Fail(s);
  std::vector<label::TrackedFrame> labelled;
  if (track_options.sequence) {
    if (Status s = label::LabelSequence(*observations, track_options.sequence_options, &labelled); !s.ok()) return Fail(s);
  }
  csv.Write(std::string(label::kBayesTrackCsvHeader) + "\n");
  Progress progress("track", static_cast<long>(observations->size()), args.quiet);
  label::TrackedFrame frame;
  std::string text;
  long detected = 0, tracked = 0, inferred = 0, noise = 0;
  for (size_t i = 0; i < observations->size(); ++i) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ngeomocap track: interrupted after %zu frames; no output written\n", i);
      return kExitInterrupted;
    }
    if (track_options.sequence) {
      frame = labelled[i];
    } else {
      tracker.Step((*observations)[i], &frame);
    }
    Count(frame, &detected, &tracked, &inferred);
    noise += frame.noise;
    text.clear();
    label::AppendTrackRows(frame, &text);
    csv.Write(text);
    progress.Update(static_cast<long>(i + 1));
  }
  if (Status s = outputs.Commit(); !s.ok()) return Fail(s);
  progress.Finish(static_cast<long>(observations->size()));
  Summary(args, observations->size(), options.profile.name, tracked, detected, inferred, noise);
  return kExitOk;
}

// Thesis Fig. 4.7: the fitted 2D body, bones in white over the overlay, held limbs grey.
void DrawBody(const ik::PlanarBodyPose& pose, cv::Mat* image) {
  auto pt = [](const Eigen::Vector2d& p) { return cv::Point(cvRound(p.x()), cvRound(p.y())); };
  const cv::Scalar bone(255, 255, 255), held(150, 150, 150);
  cv::line(*image, pt(pose.hips), pt(pose.neck), bone, 2, cv::LINE_AA);
  cv::line(*image, pt(pose.neck), pt(pose.head_top), bone, 2, cv::LINE_AA);
  for (int k = 0; k < ik::kNumLimbs; ++k) {
    const ik::PlanarLimbState& l = pose.limbs[static_cast<size_t>(k)];
    const cv::Point root = pt(k < 2 ? pose.neck : pose.hips);
    cv::line(*image, root, pt(l.anchor), bone, 2, cv::LINE_AA);
    cv::line(*image, pt(l.anchor), pt(l.middle), l.held ? held : bone, 2, cv::LINE_AA);
    cv::line(*image, pt(l.middle), pt(l.tip), l.held ? held : bone, 2, cv::LINE_AA);
    cv::circle(*image, pt(l.middle), 3, l.held ? held : bone, -1, cv::LINE_AA);
  }
}

int RunTrack(const TrackArgs& args) {
  auto profile = pipeline::FindProfile(args.profile, args.profiles_dir);
  if (!profile.ok()) return Fail(profile.status());
  pipeline::TrackLabelOptions options;
  options.extraction.h_fraction = args.h_fraction;
  options.tracker.profile = *profile;
  options.tracker.hold_frames = args.hold_frames;
  options.tracker.joined_feet = !args.no_joined_feet;
  options.tracker.swap_repair = !args.no_swap_repair;
  options.tracker.smoothing.enabled = args.smooth;
  options.tracker.fps = args.fps;
  options.sequence = args.sequence;
  ApplyTrackerFlags(args.label, &options.tracker);
  options.sequence_options.profile = *profile;
  ApplySequenceFlags(args.label, &options.sequence_options);
  if (args.no_joined_feet) options.sequence_options.joined_feet = 0;
  if (!args.candidates.empty()) return RunTrackFromFiles(args, options);
  pipeline::TrackLabeller labeller(options);
  if (Status s = labeller.Validate(); !s.ok()) return Fail(s);
  std::optional<ik::PlanarBodyFitter> fitter;
  if (!args.pose2d.empty()) {
    auto body = pipeline::LoadPlanarBody(args.rig, args.rig_map, args.planar_limits);
    if (!body.ok()) return Fail(body.status());
    fitter.emplace(*body);
  }
  // Every output or none: the track, the candidates, the 2D body, the overlay (a video, or a
  // folder of pictures removed again when the run fails).
  const bool overlay_video = !args.overlay.empty() && IsVideoPath(args.overlay);
  MaskRun run;
  if (Status s = ListMaskRun(args.masks, args.out, "", &run); !s.ok()) return Fail(s);
  for (const std::string& input : {args.profile, args.rig, args.rig_map, args.planar_limits}) run.outputs.AddInput(input);
  AtomicFile* pose_csv = run.outputs.AddFile(args.pose2d, "--pose2d");
  AtomicFile* candidates_csv = run.outputs.AddFile(args.candidates_out, "--candidates-out");
  media::VideoWriter* video = overlay_video ? run.outputs.AddVideo(args.overlay, "--overlay") : nullptr;
  OutputFolder* overlay_dir = overlay_video ? nullptr : run.outputs.AddFolder(args.overlay, "--overlay");
  if (Status s = run.Open(label::kBayesTrackCsvHeader); !s.ok()) return Fail(s);
  if (pose_csv != nullptr) pose_csv->Write(std::string(pipeline::kPose2dCsvHeader) + "\n");
  if (candidates_csv != nullptr) candidates_csv->Write(std::string(io::kCandidatesCsvHeader) + "\n");
  ik::PlanarBodyPose body_pose;
  FrameCandidates seen;
  media::MaskSequence& sequence = *run.sequence;
  std::string text;
  // Sequence labelling reads the masks twice: every frame's candidates first, then, with the
  // labels, the outputs of each frame (its candidates again when an overlay draws them).
  std::vector<label::TrackedFrame> labelled;
  if (options.sequence) {
    std::vector<label::BayesObservation> observations;
    observations.reserve(sequence.size());
    Progress seen_progress("track: candidates", static_cast<long>(sequence.size()), args.quiet);
    cv::Mat m;
    for (size_t i = 0; i < sequence.size(); ++i) {
      if (Interrupted()) {
        std::fprintf(stderr, "\ngeomocap track: interrupted after %zu frames; no output written\n", i);
        return kExitInterrupted;
      }
      if (Status s = sequence.Read(i, &m); !s.ok()) return Fail(s);
      if (Status s = labeller.Observe(m, static_cast<int>(i)); !s.ok()) return Fail(s.WithContext("mask '" + sequence.path(i).string() + "': "));
      observations.push_back(labeller.observation());
      seen_progress.Update(static_cast<long>(i + 1));
    }
    seen_progress.Finish(static_cast<long>(sequence.size()));
    if (Status s = label::LabelSequence(observations, options.sequence_options, &labelled); !s.ok()) return Fail(s);
  }
  Progress progress("track", static_cast<long>(sequence.size()), args.quiet);
  cv::Mat mask, picture;
  label::TrackedFrame frame;
  long detected = 0, tracked = 0, inferred = 0, noise = 0;
  const bool reread = !options.sequence || !args.overlay.empty() || fitter || !args.candidates_out.empty();
  for (size_t i = 0; i < sequence.size(); ++i) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ngeomocap track: interrupted after %zu frames; no output written\n", i);
      return kExitInterrupted;
    }
    if (reread) {
      if (Status s = sequence.Read(i, &mask); !s.ok()) return Fail(s);
      const Status s = options.sequence ? labeller.Observe(mask, static_cast<int>(i)) : labeller.Run(mask, static_cast<int>(i), &frame);
      if (!s.ok()) return Fail(s.WithContext("mask '" + sequence.path(i).string() + "': "));
    }
    if (options.sequence) frame = labelled[i];
    Count(frame, &detected, &tracked, &inferred);
    noise += frame.noise;
    text.clear();
    label::AppendTrackRows(frame, &text);
    run.csv->Write(text);
    if (candidates_csv != nullptr) {
      seen.frame = static_cast<int>(i);
      seen.candidates = labeller.observation().candidates;
      text.clear();
      io::AppendCandidateRows(seen, &text);
      candidates_csv->Write(text);
    }
    bool fitted = false;
    if (fitter && labeller.observation().has_silhouette) {
      if (Status s = fitter->Fit(pipeline::ToPlanarFrame(labeller.observation(), frame), static_cast<int>(i), &body_pose); !s.ok()) {
        return Fail(s.WithContext("mask '" + sequence.path(i).string() + "': "));
      }
      fitted = true;
      text.clear();
      pipeline::AppendPose2dRows(static_cast<int>(i), body_pose, &text);
      pose_csv->Write(text);
    }
    if (!args.overlay.empty()) {
      DrawOverlay(labeller, frame, &picture);
      if (fitted) DrawBody(body_pose, &picture);
      if (overlay_video) {
        if (!video->is_open()) {
          media::VideoWriterOptions vo;
          vo.fps = args.fps;
          if (Status s = video->Open(args.overlay, picture.size(), vo); !s.ok()) return Fail(s);
        }
        if (Status s = video->Write(picture); !s.ok()) return Fail(s);
      } else {
        char name[64];
        std::snprintf(name, sizeof name, "track_%05zu.png", i);
        if (Status s = media::WriteImageAtomically(fs::path(args.overlay) / name, picture); !s.ok()) return Fail(s);
        overlay_dir->Added(fs::path(args.overlay) / name);
      }
    }
    progress.Update(static_cast<long>(i + 1));
  }
  if (Status s = run.outputs.Commit(); !s.ok()) return Fail(s);
  progress.Finish(static_cast<long>(sequence.size()));
  Summary(args, sequence.size(), options.tracker.profile.name, tracked, detected, inferred, noise);
  return kExitOk;
}

}  // namespace

void AddTrackCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd = app.add_subcommand("track", "Label and track head, hands and feet over a mask sequence (thesis 3)");
  CLI::Option* masks = cmd->add_option("--masks", args->masks, "Directory of masks, a glob such as 'dir/*.png', or one file");
  CLI::Option* candidates = cmd->add_option(
      "--candidates", args->candidates, "Instead of --masks: a candidate dump of geomocap features (candidates mode)");
  CLI::Option* measures =
      cmd->add_option("--measures", args->measures, "With --candidates: the silhouette measures of geomocap features --measures");
  masks->excludes(candidates);
  candidates->needs(measures);
  measures->needs(candidates);
  cmd->add_option("--out", args->out, "Output track CSV: frame,label,x,y,intensity,state")->required();
  cmd->add_option("--candidates-out", args->candidates_out,
                  "Also write the candidates the tracker saw (frame,index,x,y,intensity,contour_index); named "
                  "X.candidates.csv beside --out X.csv, `geomocap eval --oracle` finds it")
      ->excludes(candidates);
  cmd->add_option("--profile", args->profile, "Tracking profile: a name in --profiles-dir (biped_standing, wheelchair, tennis) or a .json file")
      ->capture_default_str();
  cmd->add_option("--profiles-dir", args->profiles_dir, "Where profiles <name>.json live")->capture_default_str();
  cmd->add_option("--overlay", args->overlay,
                  "Draw the outline, the prior maps and the labels: a folder of PNGs, or a video (.mp4 .avi .mkv .webm)")
      ->excludes(candidates);
  cmd->add_option("--h", args->h_fraction, "H of the H-maxima filter as a fraction of the silhouette height")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--hold", args->hold_frames, "Frame by frame: hold a lost label at its last position up to N frames, flagged inferred")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_flag("--no-joined-feet", args->no_joined_feet, "Never label both feet at one point");
  cmd->add_flag("--no-swap-repair", args->no_swap_repair, "Frame by frame: no left/right repair after same-class fusion");
  cmd->add_flag("--smooth", args->smooth, "One Euro filter on the output trajectories (frame by frame only)");
  cmd->add_flag("--sequence", args->sequence,
                "Label the whole sequence at once (tracklets chained by min-cost paths, sides per piece) instead of "
                "frame by frame, each from the previous ones (the thesis's tracker, the default)");
  AddTrackerFlags(cmd, &args->label);
  AddSequenceFlags(cmd, &args->label);
  cmd->add_option("--fps", args->fps, "Frame rate (the One Euro filter and the overlay video)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--pose2d", args->pose2d,
                  "Also fit the 2D body model (thesis 4.2.2) and write its joints: frame,joint,x,y,held")
      ->excludes(candidates);
  cmd->add_option("--rig", args->rig, "With --pose2d: the rig whose proportions the body takes")->capture_default_str();
  cmd->add_option("--rig-map", args->rig_map, "With --pose2d: the rig's bone map")->capture_default_str();
  cmd->add_option("--planar-limits", args->planar_limits, "With --pose2d: the limbs' planar ranges")->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "No progress or summary on stderr");
  cmd->callback([args, runner, masks, candidates] {
    if (masks->count() == 0 && candidates->count() == 0) throw CLI::RequiredError("--masks or --candidates");
    *runner = [args] { return RunTrack(*args); };
  });
}

}  // namespace geomocap::cli
