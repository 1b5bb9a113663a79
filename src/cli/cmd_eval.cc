// geomocap eval: the thesis's error tables for a labelled track, or extraction scores for a
// candidate dump, against a synthetic view's ground truth (docs/GROUND_TRUTH.md).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <array>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "common.h"
#include "output_set.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/eval/ground_truth.h"
#include "geomocap/eval/metric.h"
#include "geomocap/eval/oracle.h"
#include "geomocap/eval/report_format.h"
#include "geomocap/eval/track_csv.h"
#include "geomocap/evaluation/track3d_eval.h"
#include "geomocap/io/candidates_csv.h"
#include "geomocap/pipeline/pose2d.h"
#include "geomocap/pipeline/pose3d.h"
#include "geomocap/evaluation/segmentation_eval.h"
#include "geomocap/pipeline/track3d.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::cli {
namespace {

struct EvalArgs {
  std::string truth;
  std::string track;
  std::string candidates;
  std::string masks;
  std::string plate_difference;  // a folder for the plate-difference reference masks
  double plate_threshold = pipeline::PlateDifferenceOptions{}.threshold;
  double tip_tolerance_px = pipeline::SegmentationEvalOptions{}.tip_tolerance_px;
  std::string pose2d;  // "track" or "truth": the 2D body model's input
  std::string track3d;  // the side view beside --truth (the front view): two-view 3D points
  std::string pose3d;   // "track" or "truth": the rig posed in 3D (with --track3d: two views)
  int proportion_frames = pipeline::Pose3dOptions{}.proportion_frames;
  std::string view_scale;
  double height_m = 1.75;
  std::string labels = "all";
  std::string out;
  std::string format = "md";  // md or json
  double tolerance_px = eval::EvalOptions{}.tolerance_px;
  bool oracle = false;  // score against the oracle on the candidates (eval/oracle.h)
  std::string frames_out;  // --track: every frame's outcome per label, beside the oracle's
  bool quiet = false;
  // Set by RunEval: --out, checked and opened before any work, committed by Emit().
  OutputSet* outputs = nullptr;
  AtomicFile* out_file = nullptr;
};

// Where a track's candidate dump lives by convention: X.csv -> X.candidates.csv (what
// `geomocap track --candidates-out` suggests and `batch eval` writes).
std::filesystem::path SiblingCandidates(const std::string& track) {
  std::filesystem::path p(track);
  return p.replace_extension().string() + ".candidates.csv";
}

int Fail(const Status& status) { return cli::Fail("eval", status); }

const char* OutcomeName(eval::Outcome o) {
  switch (o) {
    case eval::Outcome::kCorrect: return "correct";
    case eval::Outcome::kLabelError: return "label_error";
    case eval::Outcome::kMissedDetection: return "missed";
  }
  return "?";
}

// --frames-out: one row per truth frame and scored label, the track's outcome and position beside
// the oracle's (when candidates are given), to find the frames where a labeller loses points.
// Reads one region mask at a time. Errors name the file.
Status WriteFrameOutcomes(const std::string& view_dir, const eval::Track& track, const std::vector<FrameCandidates>* candidates,
                          const eval::EvalOptions& options, const std::string& path) {
  GEOMOCAP_ASSIGN_OR_RETURN(eval::GroundTruth truth, eval::ReadTruthJson(view_dir));
  std::string out = "frame,label,visible,outcome,x,y,regions,oracle_outcome,oracle_x,oracle_y,tip_x,tip_y\n";
  size_t t = 0, c = 0;
  char line[256];
  for (const eval::TruthFrame& tf : truth.frames) {
    GEOMOCAP_ASSIGN_OR_RETURN(eval::RegionMask regions,
                              eval::ReadRegionMask(eval::RegionMaskPath(view_dir, tf.frame), truth.image_width, truth.image_height));
    while (t < track.frames.size() && track.frames[t].frame < tf.frame) ++t;
    const eval::TrackFrame* tr = t < track.frames.size() && track.frames[t].frame == tf.frame ? &track.frames[t] : nullptr;
    const eval::FrameOutcome mine = eval::ScoreFrame(tf, regions, tr, options.tolerance_px);
    eval::TrackFrame oracle;
    eval::FrameOutcome best{};
    if (candidates != nullptr) {
      while (c < candidates->size() && (*candidates)[c].frame < tf.frame) ++c;
      const FrameCandidates* fc = c < candidates->size() && (*candidates)[c].frame == tf.frame ? &(*candidates)[c] : nullptr;
      oracle = eval::OracleFrame(tf, regions, fc, options);
      best = eval::ScoreFrame(tf, regions, &oracle, options.tolerance_px);
    }
    for (int k = 0; k < eval::kNumLabels; ++k) {
      if (!options.scored[static_cast<size_t>(k)]) continue;
      const bool has = tr != nullptr && tr->present[static_cast<size_t>(k)];
      const bool has_oracle = candidates != nullptr && oracle.present[static_cast<size_t>(k)];
      const ImagePoint p = has ? tr->position[static_cast<size_t>(k)] : ImagePoint{};
      const ImagePoint q = has_oracle ? oracle.position[static_cast<size_t>(k)] : ImagePoint{};
      const ImagePoint tip = tf.tips[static_cast<size_t>(k)];
      std::string inside;  // the regions the label lies in: where a wrong label went
      for (int j = 0; has && j < eval::kNumLabels; ++j) {
        if (!eval::InsideRegion(regions, j, p, options.tolerance_px)) continue;
        inside += (inside.empty() ? "" : "+") + std::string(eval::kLabelNames[static_cast<size_t>(j)]);
      }
      std::snprintf(line, sizeof line, "%d,%s,%d,%s,%s,%s,%s,%s,%s,%s,%.1f,%.1f\n", tf.frame, eval::kLabelNames[static_cast<size_t>(k)].data(),
                    tf.visible[static_cast<size_t>(k)] ? 1 : 0, OutcomeName(mine.label_level[static_cast<size_t>(k)]),
                    has ? std::to_string(p.x).c_str() : "", has ? std::to_string(p.y).c_str() : "", inside.c_str(),
                    candidates != nullptr ? OutcomeName(best.label_level[static_cast<size_t>(k)]) : "",
                    has_oracle ? std::to_string(q.x).c_str() : "", has_oracle ? std::to_string(q.y).c_str() : "",
                    static_cast<double>(tip.x), static_cast<double>(tip.y));
      out += line;
    }
  }
  return WriteFileAtomically(path, out);
}

// The report to --out (atomically) or standard output.
int Emit(const EvalArgs& args, const std::string& text) {
  if (args.out_file != nullptr) {
    args.out_file->Write(text);
    if (Status s = args.outputs->Commit(); !s.ok()) return Fail(s);
    return kExitOk;
  }
  std::fwrite(text.data(), 1, text.size(), stdout);
  if (std::fflush(stdout) != 0) return Fail(IoError("cannot write to standard output"));
  return kExitOk;
}

// What the pose evaluations run with: the standing profile and the vitruvian bone map (the
// benchmark views are rendered from the vitruvian rig).
struct PoseEvalDefaults {
  label::TrackingProfile profile;
  rig::BoneMap map;
};
StatusOr<PoseEvalDefaults> LoadPoseEvalDefaults() {
  PoseEvalDefaults d;
  GEOMOCAP_ASSIGN_OR_RETURN(d.profile, pipeline::FindProfile("biped_standing", DefaultProfilesDir()));
  GEOMOCAP_ASSIGN_OR_RETURN(d.map, rig::LoadBoneMapJson(std::filesystem::path(DefaultRigsDir()) / "maps" / "vitruvian.json"));
  return d;
}

// Segmentation quality: every mask of `args.masks` (or the plate-difference reference masks,
// written first) against the view's perfect segmentation and its visible extremity tips.
int RunMaskEval(const EvalArgs& args) {
  pipeline::SegmentationEvalOptions options;
  options.boundary_tolerance_px = args.tolerance_px;
  options.tip_tolerance_px = args.tip_tolerance_px;
  std::string masks = args.masks;
  if (!args.plate_difference.empty()) {
    pipeline::PlateDifferenceOptions po;
    po.threshold = args.plate_threshold;
    auto written = pipeline::WritePlateDifferenceMasks(args.truth, args.plate_difference, po);
    if (!written.ok()) return Fail(written.status());
    masks = args.plate_difference;
  }
  auto report = pipeline::EvaluateSegmentation(args.truth, masks, options);
  if (!report.ok()) return Fail(report.status());
  const std::string text = args.format == "json" ? pipeline::FormatSegmentationJson(*report, options)
                                                 : pipeline::FormatSegmentationMarkdown(*report, options);
  if (const int code = Emit(args, text); code != kExitOk) return code;
  if (!args.quiet) {
    for (const std::string& w : report->warnings) std::fprintf(stderr, "eval: warning: %s\n", w.c_str());
  }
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

// The 2D animation model on the view's masks against truth.json's joints, in % of the height.
int RunPose2dEval(const EvalArgs& args) {
  namespace fs = std::filesystem;
  const fs::path rigs(DefaultRigsDir());
  auto body = pipeline::LoadPlanarBody(rigs / "vitruvian.json", rigs / "maps" / "vitruvian.json", rigs / "limits" / "planar_2d.json");
  if (!body.ok()) return Fail(body.status());
  auto defaults = LoadPoseEvalDefaults();
  if (!defaults.ok()) return Fail(defaults.status());
  pipeline::Pose2dOptions options;
  options.track.tracker.profile = defaults->profile;
  options.body = *body;
  const auto input = args.pose2d == "truth" ? pipeline::Pose2dInput::kTruthTips : pipeline::Pose2dInput::kTracked;
  auto r = pipeline::EvaluatePose2d(args.truth, options, input, defaults->map);
  if (!r.ok()) return Fail(r.status());
  std::string text = "## 2D body model, view " + args.truth + ", input: " +
                     (input == pipeline::Pose2dInput::kTruthTips ? "true extremities" : "tracked extremities") + "\n\n";
  char line[256];
  std::snprintf(line, sizeof line, "%ld frames, standing height %.1f px; %ld limb-frames held, %ld outside their ranges.\n\n",
                r->frames, r->height_px, r->limbs_held, r->limit_violations);
  text += line;
  text += "| joints | samples | median error (% of height) | 90th percentile (% of height) |\n| --- | ---: | ---: | ---: |\n";
  for (const pipeline::Pose2dJointError& row : r->rows) {
    std::snprintf(line, sizeof line, "| %s | %ld | %.2f | %.2f |\n", row.joint.c_str(), row.samples, row.median_pct, row.p90_pct);
    text += line;
  }
  return Emit(args, text);
}

// Two-view 3D points (thesis 4.1) against the truth's 3D extremity joints, cm.
int RunTrack3dEval(const EvalArgs& args) {
  auto defaults = LoadPoseEvalDefaults();
  if (!defaults.ok()) return Fail(defaults.status());
  pipeline::Track3dOptions options;
  options.front.tracker.profile = defaults->profile;
  options.side.tracker.profile = defaults->profile;
  pipeline::ParseViewScale(args.view_scale, &options.scale);
  auto r = pipeline::EvaluateTrack3d(args.truth, args.track3d, options, args.height_m);
  if (!r.ok()) return Fail(r.status());
  std::string text = "## Two-view 3D points, " + args.truth + " + " + args.track3d + "\n\n";
  char line[256];
  std::snprintf(line, sizeof line,
                "%ld frames, subject %.2f m; points from both views %ld, from one %ld, held %ld; %ld key frames. Each frame "
                "aligned by its mean offset (the views are uncalibrated).\n\n",
                r->frames, args.height_m, r->both, r->one_view, r->held, r->key_frames);
  text += line;
  text += "| label | samples | median error (cm) | 90th percentile (cm) |\n| --- | ---: | ---: | ---: |\n";
  for (const pipeline::Track3dLabelError& row : r->rows) {
    std::snprintf(line, sizeof line, "| %s | %ld | %.1f | %.1f |\n", row.label.c_str(), row.samples, row.median_cm, row.p90_cm);
    text += line;
  }
  return Emit(args, text);
}

// The vitruvian rig posed from the 3D points (or the true extremities) against the body's true
// role points: cm, flexion degrees, limits.
int RunPose3dEval(const EvalArgs& args) {
  namespace fs = std::filesystem;
  const fs::path rigs(DefaultRigsDir());
  auto rig = rig::LoadRigJson(rigs / "vitruvian.json");
  if (!rig.ok()) return Fail(rig.status());
  auto defaults = LoadPoseEvalDefaults();
  if (!defaults.ok()) return Fail(defaults.status());
  pipeline::Pose3dEvalOptions options;
  options.track.front.tracker.profile = defaults->profile;
  options.track.side.tracker.profile = defaults->profile;
  pipeline::ParseViewScale(args.view_scale, &options.track.scale);
  options.pose.height_m = args.height_m;
  options.pose.proportion_frames = args.proportion_frames;
  options.input = args.pose3d == "truth" ? pipeline::Pose3dInput::kTruthTips : pipeline::Pose3dInput::kTracked;
  auto r = pipeline::EvaluatePose3d(args.truth, args.track3d, *rig, defaults->map, options);
  if (!r.ok()) return Fail(r.status());
  std::string text = "## 3D pose of the vitruvian rig, " + args.truth + (args.track3d.empty() ? " (one camera)" : " + " + args.track3d) +
                     ", input: " + (args.pose3d == "truth" ? "true extremities" : "tracked extremities") + "\n\n";
  char line[320];
  std::snprintf(line, sizeof line,
                "%ld frames, subject %.2f m; proportions arms %.3f, legs %.3f, trunk %.3f; %ld frames with a joint outside its "
                "limits; IK %.2f ms per frame (median). Distances after aligning each frame by its mean offset.\n\n",
                r->frames, args.height_m, r->proportions.arms, r->proportions.legs, r->proportions.trunk, r->frames_outside_limits,
                r->solve_ms_median);
  text += line;
  text += "| compared | samples | median | 90th percentile |\n| --- | ---: | ---: | ---: |\n";
  for (const pipeline::Pose3dEvalRow& row : r->rows) {
    std::snprintf(line, sizeof line, "| %s | %ld | %.1f %s | %.1f %s |\n", row.what.c_str(), row.samples, row.median, row.unit.c_str(), row.p90,
                  row.unit.c_str());
    text += line;
  }
  return Emit(args, text);
}

int Evaluate(const EvalArgs& args);

int RunEval(const EvalArgs& given) {
  // The report's file checked before any work: not an input, not a device or a folder.
  OutputSet outputs;
  for (const std::string& input : {given.truth, given.track, given.candidates, given.masks, given.track3d}) outputs.AddInput(input);
  EvalArgs args = given;
  args.outputs = &outputs;
  args.out_file = outputs.AddFile(args.out, "--out");
  if (Status s = outputs.Open(); !s.ok()) return Fail(s);
  return Evaluate(args);
}

int Evaluate(const EvalArgs& args) {
  if (!args.pose3d.empty()) return RunPose3dEval(args);
  if (!args.track3d.empty()) return RunTrack3dEval(args);
  if (!args.pose2d.empty()) return RunPose2dEval(args);
  if (!args.masks.empty() || !args.plate_difference.empty()) return RunMaskEval(args);
  eval::EvalOptions options;
  if (Status s = ParseLabels(args.labels, &options.scored); !s.ok()) return Fail(s);
  options.tolerance_px = args.tolerance_px;
  std::string text;
  std::vector<std::string> warnings;
  std::string candidates_path = args.candidates;
  if (args.oracle && candidates_path.empty()) {
    // --oracle --track X.csv: the dump the track came from, by the naming convention.
    const std::filesystem::path sibling = SiblingCandidates(args.track);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(sibling, ec)) {
      return Fail(NotFoundError("--oracle: no candidate dump for '" + args.track + "': give --candidates FILE, or write '" +
                                sibling.string() + "' beside the track (geomocap track --candidates-out, or geomocap "
                                "features --mode candidates on the same masks)"));
    }
    candidates_path = sibling.string();
  }
  if (!args.track.empty()) {
    auto track = eval::ReadTrackCsv(args.track);
    if (!track.ok()) return Fail(track.status());
    StatusOr<eval::EvalReport> report = Status::Ok();
    std::vector<FrameCandidates> candidates;
    if (candidates_path.empty()) {
      report = eval::EvaluateTrack(args.truth, *track, options);
    } else {
      auto read = io::ReadCandidatesCsv(candidates_path);
      if (!read.ok()) return Fail(read.status());
      candidates = std::move(*read);
      report = eval::EvaluateTrackWithOracle(args.truth, *track, candidates, options, candidates_path);
    }
    if (report.ok() && !args.frames_out.empty()) {
      if (Status s = WriteFrameOutcomes(args.truth, *track, candidates_path.empty() ? nullptr : &candidates, options, args.frames_out);
          !s.ok()) {
        return Fail(s);
      }
    }
    if (!report.ok()) return Fail(report.status());
    text = args.format == "json" ? eval::FormatJson(*report) : eval::FormatMarkdown(*report);
    warnings = report->warnings;
  } else if (args.oracle) {
    // The oracle labelling of the candidates on its own: the floor any labeller reaches on them.
    auto candidates = io::ReadCandidatesCsv(candidates_path);
    if (!candidates.ok()) return Fail(candidates.status());
    auto report = eval::EvaluateCandidates(args.truth, *candidates, options, candidates_path);
    if (!report.ok()) return Fail(report.status());
    eval::EvalReport floor = report->oracle;
    floor.warnings.insert(floor.warnings.begin(), "the oracle labelling of " + candidates_path +
                                                      " (the best any labeller reaches on these candidates)");
    text = args.format == "json" ? eval::FormatJson(floor) : eval::FormatMarkdown(floor);
    warnings = report->oracle.warnings;
  } else {
    auto candidates = io::ReadCandidatesCsv(args.candidates);
    if (!candidates.ok()) return Fail(candidates.status());
    auto report = eval::EvaluateCandidates(args.truth, *candidates, options, args.candidates);
    if (!report.ok()) return Fail(report.status());
    text = args.format == "json" ? eval::FormatJson(*report) : eval::FormatMarkdown(*report);
    warnings = report->oracle.warnings;
  }
  if (const int code = Emit(args, text); code != kExitOk) return code;
  if (!args.quiet) {
    for (const std::string& w : warnings) Warn("eval", w);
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
  CLI::Option* candidates = cmd->add_option(
      "--candidates", args->candidates,
      "Candidate CSV from `geomocap features` (or `track --candidates-out`): scored alone, or with --track the "
      "candidates the labeller saw, for the oracle and loss columns");
  CLI::Option* oracle = cmd->add_flag(
      "--oracle", args->oracle,
      "Score against the oracle: the best labelling of the candidates given the truth, the floor of any labeller "
      "(with --track: oracle and loss columns, the candidates from --candidates or the track's X.candidates.csv; "
      "with --candidates alone: the oracle's own table)");
  CLI::Option* masks = cmd->add_option("--masks", args->masks,
                                       "Segmented masks (folder or glob of mask_NNNNN.png) to score against the view's perfect ones: "
                                       "visible extremity tips inside the mask, IoU (mean, 5th percentile, min), boundary F");
  CLI::Option* plate = cmd->add_option("--plate-difference", args->plate_difference,
                                       "Write the reference masks of the simplest segmenter (largest channel difference from the "
                                       "view's background.png above --plate-threshold, 3x3 opening) of the view's video into this "
                                       "folder and score them like --masks");
  cmd->add_option("--plate-threshold", args->plate_threshold, "--plate-difference: grey levels")
      ->check(CLI::Range(1.0, 254.0))
      ->capture_default_str();
  cmd->add_option("--tip-tolerance", args->tip_tolerance_px,
                  "--masks: a visible tip is inside when a mask pixel lies within this many pixels")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  CLI::Option* pose2d = cmd->add_option("--pose2d", args->pose2d,
                                        "Score the 2D body model (thesis 4.2.2) on the view's masks against its 2D joints, its "
                                        "extremities from the tracker (track) or the truth (truth)")
                            ->check(CLI::IsMember({"track", "truth"}));
  CLI::Option* track3d = cmd->add_option("--track3d", args->track3d,
                                         "The side view beside --truth (the front view): score the two-view 3D points (thesis 4.1) "
                                         "against the truth's 3D joints");
  CLI::Option* pose3d = cmd->add_option("--pose3d", args->pose3d,
                                        "Score the vitruvian rig posed in 3D by inverse kinematics against the body's true joints "
                                        "(cm, elbow and knee flexion, limits), from our 3D points (track) or the true extremities "
                                        "(truth); with --track3d SIDE_VIEW from two views, without it from the front view alone")
                            ->check(CLI::IsMember({"track", "truth"}));
  cmd->add_option("--height", args->height_m, "With --track3d or --pose3d: the subject's height in metres")
      ->check(CLI::Range(0.5, 2.5))
      ->capture_default_str();
  cmd->add_option("--proportion-frames", args->proportion_frames,
                  "With --pose3d: the first frames the limb proportions are fitted on (0: the rig's own)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  AddViewScaleOption(cmd, &args->view_scale);
  track3d->excludes(track);
  track3d->excludes(pose2d);
  pose3d->excludes(track);
  pose3d->excludes(pose2d);
  pose3d->excludes(candidates);
  pose3d->excludes(masks);
  pose2d->excludes(track);
  pose2d->excludes(candidates);
  pose2d->excludes(masks);
  oracle->excludes(masks);
  oracle->excludes(plate);
  oracle->excludes(pose2d);
  oracle->excludes(track3d);
  oracle->excludes(pose3d);
  masks->excludes(track);
  masks->excludes(candidates);
  plate->excludes(masks);
  plate->excludes(track);
  plate->excludes(candidates);
  plate->excludes(pose2d);
  plate->excludes(pose3d);
  plate->excludes(track3d);
  cmd->add_option("--format", args->format, "Output format: md (Markdown table) or json")
      ->transform(CLI::IsMember({"md", "json"}, CLI::ignore_case))
      ->capture_default_str();
  cmd->add_option("--tolerance", args->tolerance_px, "Region dilation radius in pixels (--masks: boundary F's match distance)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--labels", args->labels,
                  "--track: the labels to score, comma-separated (e.g. head,left_hand,right_hand for a wheelchair user)")
      ->capture_default_str();
  CLI::Option* frames_out = cmd->add_option(
      "--frames-out", args->frames_out,
      "--track: also write every frame's outcome per label (frame,label,visible,outcome,x,y,regions the label lies in, and with candidates "
      "the oracle's oracle_outcome,oracle_x,oracle_y; tip_x,tip_y) as CSV, to find where a labeller loses");
  frames_out->needs(track);
  cmd->add_option("--out", args->out, "Write the report here (atomically) instead of standard output");
  cmd->add_flag("--quiet,-q", args->quiet, "No warnings on stderr");
  // Exactly one input: CLI11 enforces "not both"; "not neither" is checked here so that the
  // message names both options.
  cmd->callback([args, runner] {
    // --pose3d with --track3d is one input (two views).
    const bool side_only = !args->track3d.empty() && args->pose3d.empty();
    // --track with --candidates is one input (the track and what its labeller saw).
    const bool scored = !args->track.empty() || !args->candidates.empty();
    if (args->oracle && args->track.empty() && args->candidates.empty()) {
      throw CLI::ValidationError("eval", "--oracle needs --candidates FILE, or --track FILE with its X.candidates.csv beside it");
    }
    if (!scored + args->masks.empty() + args->plate_difference.empty() + args->pose2d.empty() + !side_only + args->pose3d.empty() != 5) {
      throw CLI::ValidationError("eval",
                                 "give exactly one of --track FILE [--candidates FILE], --candidates FILE, --masks DIR, --plate-difference DIR, "
                                 "--pose2d track|truth, --track3d SIDE_VIEW or --pose3d track|truth [--track3d SIDE_VIEW]");
    }
    *runner = [args] { return RunEval(*args); };
  });
}

}  // namespace geomocap::cli
