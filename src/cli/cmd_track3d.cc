// geomocap track3d: a frontal and a lateral mask sequence (two orthogonal, uncalibrated,
// synchronised cameras; thesis 4.1) -> 3D crucial points per frame, fused and tracked in 3D.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "geomocap/core/progress.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/pipeline/track3d.h"
#include "interrupt.h"
#include "mask_run.h"

namespace geomocap::cli {
namespace {

struct Track3dArgs {
  std::string front, side, out;
  std::string front_profile = "biped_standing";
  std::string side_profile = "biped_standing";
  std::string profiles_dir = DefaultProfilesDir();
  double height_m = 0;
  double y_tolerance = fusion::FusionOptions{}.y_tolerance;
  double max_jump = fusion::Tracker3dOptions{}.max_jump;
  int hold = fusion::Tracker3dOptions{}.hold_frames;
  bool quiet = false;
};

int Fail(const Status& s) {
  std::fprintf(stderr, "geomocap track3d: error: %s\n", s.message().c_str());
  return kExitFailure;
}

int RunTrack3d(const Track3dArgs& args) {
  pipeline::Track3dOptions options;
  auto fp = pipeline::FindProfile(args.front_profile, args.profiles_dir);
  if (!fp.ok()) return Fail(fp.status());
  auto sp = pipeline::FindProfile(args.side_profile, args.profiles_dir);
  if (!sp.ok()) return Fail(sp.status());
  options.front.tracker.profile = *fp;
  options.side.tracker.profile = *sp;
  options.fusion.y_tolerance = args.y_tolerance;
  options.tracker.max_jump = args.max_jump;
  options.tracker.hold_frames = args.hold;
  pipeline::Track3dRunner runner(options);
  if (Status s = runner.Validate(); !s.ok()) return Fail(s);

  MaskRun run;
  if (Status s = OpenMaskRun(args.front, args.out, "", pipeline::kPoints3dCsvHeader, &run); !s.ok()) return Fail(s);
  auto side_files = media::ListImageFiles(args.side);
  if (!side_files.ok()) return Fail(side_files.status());
  media::MaskSequence& front = *run.sequence;
  media::MaskSequence side(std::move(*side_files));
  if (front.size() != side.size()) {
    return Fail(DataError("the views differ in length: " + std::to_string(front.size()) + " front masks ('" + args.front + "'), " +
                          std::to_string(side.size()) + " side masks ('" + args.side + "'); they must be synchronised"));
  }
  Progress progress("track3d", static_cast<long>(front.size()), args.quiet);
  cv::Mat fm, sm;
  fusion::TrackedFrame3d points;
  std::string text;
  long both = 0, one = 0, held = 0, key_frames = 0;
  for (size_t i = 0; i < front.size(); ++i) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ngeomocap track3d: interrupted after %zu frames; no output written\n", i);
      return kExitInterrupted;
    }
    if (Status s = front.Read(i, &fm); !s.ok()) return Fail(s);
    if (Status s = side.Read(i, &sm); !s.ok()) return Fail(s);
    if (Status s = runner.Run(fm, sm, static_cast<int>(i), &points); !s.ok()) {
      return Fail(s.WithContext("frame " + std::to_string(i) + " ('" + front.path(i).string() + "', '" + side.path(i).string() + "'): "));
    }
    for (const auto& p : points.points) {
      if (!p) continue;
      both += p->source == fusion::Source::kBothViews ? 1 : 0;
      one += p->source == fusion::Source::kFrontOnly || p->source == fusion::Source::kSideOnly ? 1 : 0;
      held += p->source == fusion::Source::kHeld ? 1 : 0;
    }
    key_frames += points.key_frame ? 1 : 0;
    text.clear();
    pipeline::AppendPoints3dRows(static_cast<int>(i), points, args.height_m, &text);
    run.csv.Write(text);
    progress.Update(static_cast<long>(i + 1));
  }
  if (Status s = run.csv.Commit(); !s.ok()) return Fail(s);
  progress.Finish(static_cast<long>(front.size()));
  if (!args.quiet) {
    std::fprintf(stderr, "track3d: %zu frames: %ld points from both views, %ld from one, %ld held; %ld key frames -> %s\n",
                 front.size(), both, one, held, key_frames, args.out.c_str());
  }
  return kExitOk;
}

}  // namespace

void AddTrack3dCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<Track3dArgs>();
  CLI::App* cmd = app.add_subcommand("track3d", "3D crucial points from a frontal and a lateral mask sequence (thesis 4.1)");
  cmd->add_option("--front", args->front, "Masks of the frontal view: a directory, a glob or one file")->required();
  cmd->add_option("--side", args->side, "Masks of the lateral view (camera on the subject's left), frame for frame")->required();
  cmd->add_option("--out", args->out, "Output CSV: frame,label,x,y,z,source")->required();
  cmd->add_option("--profile", args->front_profile, "Tracking profile of the frontal view")->capture_default_str();
  cmd->add_option("--side-profile", args->side_profile, "Tracking profile of the lateral view")->capture_default_str();
  cmd->add_option("--profiles-dir", args->profiles_dir, "Where profiles <name>.json live")->capture_default_str();
  cmd->add_option("--height", args->height_m, "The subject's height in metres: coordinates in metres (else in heights)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--y-tolerance", args->y_tolerance, "Normalised heights within which two views' points match")
      ->check(CLI::Range(0.001, 0.5))
      ->capture_default_str();
  cmd->add_option("--max-jump", args->max_jump, "3D tracking: the largest move per frame, in subject heights")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--hold", args->hold, "3D tracking: frames a point lost in both views keeps its last position")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "No progress or summary on stderr");
  cmd->callback([args, runner] { *runner = [args] { return RunTrack3d(*args); }; });
}

}  // namespace geomocap::cli
