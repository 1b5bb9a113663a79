// geomocap eval: the thesis's error tables for a labelled track, or extraction scores for a
// candidate dump, against a synthetic view's ground truth (docs/GROUND_TRUTH.md).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <array>
#include <sstream>
#include <string>

#include "commands.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/eval/metric.h"
#include "geomocap/eval/report_format.h"
#include "geomocap/eval/track_csv.h"
#include "geomocap/io/candidates_csv.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/segment/segmenter.h"

namespace geomocap::cli {
namespace {

struct EvalArgs {
  std::string truth;
  std::string track;
  std::string candidates;
  std::string masks;
  std::string labels = "all";
  std::string out;
  std::string format = "md";  // md or json
  double tolerance_px = eval::EvalOptions{}.tolerance_px;
  bool quiet = false;
};

int Fail(const Status& status) {
  std::fprintf(stderr, "geomocap eval: error: %s\n", status.message().c_str());
  return kExitFailure;
}

// Segmentation quality: every mask of `args.masks` against the view's perfect segmentation
// (clean/ when the view has noise models, else masks/), matched by file name.
int RunMaskEval(const EvalArgs& args) {
  namespace fs = std::filesystem;
  const fs::path view(args.truth);
  const fs::path truth_dir = fs::is_directory(view / "clean") ? view / "clean" : view / "masks";
  auto files = media::ListImageFiles(args.masks);
  if (!files.ok()) return Fail(files.status());
  media::MaskSequence ours(*files);
  cv::Mat a, t;
  double iou_sum = 0, bf_sum = 0, iou_min = 1;
  long n = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    if (Status s = ours.Read(i, &a); !s.ok()) return Fail(s);
    const fs::path truth_file = truth_dir / ours.path(i).filename();
    auto truth_files = media::ListImageFiles(truth_file.string());
    if (!truth_files.ok()) return Fail(NotFoundError("'" + truth_file.string() + "': no perfect mask for '" + ours.path(i).string() + "'"));
    media::MaskSequence one(*truth_files);
    if (Status s = one.Read(0, &t); !s.ok()) return Fail(s);
    if (t.size() != a.size()) return Fail(DataError("'" + ours.path(i).string() + "': size differs from '" + truth_file.string() + "'"));
    const double iou = segment::MaskIoU(a, t);
    iou_sum += iou;
    iou_min = std::min(iou_min, iou);
    bf_sum += segment::BoundaryFScore(a, t, args.tolerance_px);
    ++n;
  }
  char line[256];
  std::snprintf(line, sizeof line, "| masks | frames | mean IoU | min IoU | mean boundary F (%.3g px) |\n| --- | ---: | ---: | ---: | ---: |\n"
                "| %s | %ld | %.3f | %.3f | %.3f |\n", args.tolerance_px, args.masks.c_str(), n, iou_sum / static_cast<double>(n), iou_min,
                bf_sum / static_cast<double>(n));
  const std::string text = line;
  if (args.out.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return kExitOk;
  }
  if (Status s = WriteFileAtomically(args.out, text); !s.ok()) return Fail(s);
  return kExitOk;
}

// "all" or a comma-separated list of label names: the labels to score.
Status ParseLabels(const std::string& text, std::array<bool, eval::kNumLabels>* scored) {
  if (text == "all") return Status::Ok();
  scored->fill(false);
  std::stringstream in(text);
  for (std::string name; std::getline(in, name, ',');) {
    const int k = eval::LabelIndex(name);
    if (k < 0) return InvalidArgumentError("--labels: unknown label '" + name + "' (head, left_hand, right_hand, left_foot, right_foot)");
    (*scored)[static_cast<size_t>(k)] = true;
  }
  return Status::Ok();
}

int RunEval(const EvalArgs& args) {
  if (!args.masks.empty()) return RunMaskEval(args);
  eval::EvalOptions options;
  if (Status s = ParseLabels(args.labels, &options.scored); !s.ok()) return Fail(s);
  options.tolerance_px = args.tolerance_px;
  std::string text;
  std::vector<std::string> warnings;
  if (!args.track.empty()) {
    auto track = eval::ReadTrackCsv(args.track);
    if (!track.ok()) return Fail(track.status());
    auto report = eval::EvaluateTrack(args.truth, *track, options);
    if (!report.ok()) return Fail(report.status());
    text = args.format == "json" ? eval::FormatJson(*report) : eval::FormatMarkdown(*report);
    warnings = report->warnings;
  } else {
    auto candidates = io::ReadCandidatesCsv(args.candidates);
    if (!candidates.ok()) return Fail(candidates.status());
    auto report = eval::EvaluateCandidates(args.truth, *candidates, options, args.candidates);
    if (!report.ok()) return Fail(report.status());
    text = args.format == "json" ? eval::FormatJson(*report) : eval::FormatMarkdown(*report);
  }
  if (args.out.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    if (std::fflush(stdout) != 0) return Fail(IoError("cannot write to standard output"));
  } else {
    if (Status s = WriteFileAtomically(args.out, text); !s.ok()) return Fail(s);
  }
  if (!args.quiet) {
    for (const std::string& w : warnings) std::fprintf(stderr, "eval: warning: %s\n", w.c_str());
  }
  return kExitOk;
}

}  // namespace

void AddEvalCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Error rates of a track (label errors, missed detections; thesis 2.3.4, 3.5) or candidate scores");
  cmd->add_option("--truth", args->truth, "View folder of a synthetic sequence: truth.json and regions/")->required();
  CLI::Option* track = cmd->add_option("--track", args->track, "Track CSV: frame,label,x,y[,intensity,...]");
  CLI::Option* candidates =
      cmd->add_option("--candidates", args->candidates, "Candidate CSV from `geomocap features`");
  CLI::Option* masks = cmd->add_option("--masks", args->masks,
                                       "Segmented masks (folder or glob) to score against the view's perfect ones: IoU, boundary F");
  track->excludes(candidates);
  candidates->excludes(track);
  masks->excludes(track);
  masks->excludes(candidates);
  cmd->add_option("--format", args->format, "Output format: md (Markdown table) or json")
      ->transform(CLI::IsMember({"md", "json"}, CLI::ignore_case))
      ->capture_default_str();
  cmd->add_option("--tolerance", args->tolerance_px, "Region dilation radius in pixels")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--labels", args->labels,
                  "--track: the labels to score, comma-separated (e.g. head,left_hand,right_hand for a wheelchair user)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Write the report here (atomically) instead of standard output");
  cmd->add_flag("--quiet,-q", args->quiet, "No warnings on stderr");
  // Exactly one input: CLI11 enforces "not both"; "not neither" is checked here so that the
  // message names both options.
  cmd->callback([args, runner] {
    if (args->track.empty() + args->candidates.empty() + args->masks.empty() != 2) {
      throw CLI::ValidationError("eval", "give exactly one of --track FILE, --candidates FILE or --masks DIR");
    }
    *runner = [args] { return RunEval(*args); };
  });
}

}  // namespace geomocap::cli
