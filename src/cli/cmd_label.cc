// geomocap label: head, hands and feet of every frame of a mask sequence (thesis 2.4, intra-image,
// no temporal information), as the DESIGN.md track CSV plus a per-frame reliability column.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "mask_run.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/core/progress.h"
#include "geomocap/label/intra.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/pipeline/intra_labeller.h"
#include "interrupt.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

struct LabelArgs {
  std::string mode = "intra";
  std::string masks;
  std::string out;
  std::string debug_dir;
  float h_fraction = features::ExtractionOptions{}.h_fraction;
  float torso_erosion = features::TorsoOptions{}.erosion_fraction;
  bool quiet = false;
};

int Fail(const Status& status) { return cli::Fail("label", status); }

// The thesis's colours (2.4.4): head red, hands green, feet blue (BGR).
cv::Scalar Colour(int extremity) {
  if (extremity == 0) return {0, 0, 255};
  return extremity <= 2 ? cv::Scalar(0, 200, 0) : cv::Scalar(255, 80, 0);
}

int RunLabel(const LabelArgs& args) {
  pipeline::IntraLabelOptions options;
  options.extraction.h_fraction = args.h_fraction;
  options.skeleton.torso.erosion_fraction = args.torso_erosion;
  pipeline::IntraLabeller labeller(options);
  if (Status s = labeller.Validate(); !s.ok()) return Fail(s);

  MaskRun run;
  if (Status s = ListMaskRun(args.masks, args.out, args.debug_dir, &run); !s.ok()) return Fail(s);
  if (Status s = run.Open(label::kTrackCsvHeader); !s.ok()) return Fail(s);
  media::MaskSequence& sequence = *run.sequence;
  AtomicFile& csv = *run.csv;
  std::string text;

  Progress progress("label", static_cast<long>(sequence.size()), args.quiet);
  cv::Mat mask;
  label::LabelledFrame frame;
  long rows = 0, below_five = 0, with_loops = 0;
  std::vector<features::DebugMark> marks;
  for (size_t i = 0; i < sequence.size(); ++i) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ngeomocap label: interrupted after %zu frames; no output written\n", i);
      return kExitInterrupted;
    }
    if (Status s = sequence.Read(i, &mask); !s.ok()) return Fail(s);
    if (Status s = labeller.Run(mask, static_cast<int>(i), &frame); !s.ok()) {
      return Fail(s.WithContext("mask '" + sequence.path(i).string() + "': "));
    }
    if (frame.points_used < 5) ++below_five;
    if (frame.loops > 0) ++with_loops;
    text.clear();
    label::AppendTrackRows(frame, &text);
    for (const auto& l : frame.labels) rows += l.present ? 1 : 0;
    csv.Write(text);
    if (!args.debug_dir.empty()) {
      marks.clear();
      for (const Candidate& c : labeller.features().points) marks.push_back({c.position, cv::Scalar(200, 200, 200)});
      for (int k = 0; k < label::kNumExtremities; ++k) {
        const auto& l = frame.labels[static_cast<size_t>(k)];
        if (l.present) marks.push_back({l.position, Colour(k)});
      }
      const cv::Mat panel =
          features::DrawSkeletonPanel(labeller.skeleton(), marks, labeller.features().centre_of_gravity);
      char name[64];
      std::snprintf(name, sizeof name, "label_%05zu.png", i);
      if (Status s = media::WriteImageAtomically(fs::path(args.debug_dir) / name, panel); !s.ok()) return Fail(s);
      std::snprintf(name, sizeof name, "maps_%05zu.png", i);
      const cv::Mat maps = features::DrawSkeletonMaps(labeller.skeleton(), labeller.features());
      if (Status s = media::WriteImageAtomically(fs::path(args.debug_dir) / name, maps); !s.ok()) return Fail(s);
    }
    progress.Update(static_cast<long>(i + 1));
  }
  if (Status s = run.outputs.Commit(); !s.ok()) return Fail(s);
  progress.Finish(static_cast<long>(sequence.size()));
  if (!args.quiet) {
    std::fprintf(stderr, "label: %ld labels in %zu frames -> %s (%ld frames with fewer than 5 points, %ld with loops)\n",
                 rows, sequence.size(), args.out.c_str(), below_five, with_loops);
  }
  return kExitOk;
}

}  // namespace

void AddLabelCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<LabelArgs>();
  CLI::App* cmd = app.add_subcommand("label", "Label head, hands and feet of a mask sequence (thesis 2.4)");
  cmd->add_option("--mode", args->mode, "intra: every frame on its own (thesis 2.4)")
      ->check(CLI::IsMember({"intra"}))
      ->capture_default_str();
  cmd->add_option("--masks", args->masks, "Directory of masks, a glob such as 'dir/*.png', or one file")->required();
  cmd->add_option("--out", args->out, "Output track CSV: frame,label,x,y,intensity,reliability")->required();
  cmd->add_option("--h-fraction", args->h_fraction, "Initial H as a fraction of the silhouette height")
      ->check(CLI::Range(0.0001, 0.9999))
      ->capture_default_str();
  cmd->add_option("--torso-erosion", args->torso_erosion, "Torso erosion radius as a fraction of the silhouette height")
      ->check(CLI::Range(0.0, 0.4999))
      ->capture_default_str();
  cmd->add_option("--debug-dir", args->debug_dir,
                  "Write two debug images per frame: label_N.png (raw and pruned skeleton, torso axis, labels: head red, hands green, feet blue) and maps_N.png (the geodesic skeleton maps)");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress or summary on stderr");
  cmd->callback([args, runner] { *runner = [args] { return RunLabel(*args); }; });
}

}  // namespace geomocap::cli
