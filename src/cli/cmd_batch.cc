// geomocap batch synth|eval: many benchmark sequences from manifests, in parallel on all cores.
// One sequence's failure is reported and the others carry on; the exit code says whether all
// succeeded.
#include <chrono>
#include <functional>
#include <map>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/eval/report_format.h"
#include "geomocap/io/candidates_csv.h"
#include "geomocap/pipeline/extraction_eval.h"
#include "geomocap/pipeline/label_eval.h"
#include "geomocap/pipeline/track_eval.h"
#include "geomocap/pipeline/parallel.h"
#include "geomocap/pipeline/sequence_spec.h"
#include "interrupt.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

struct BatchArgs {
  std::vector<std::string> manifests;
  std::string out;
  int jobs = 0;
  bool quiet = false;
  // eval only
  float h_fraction = features::ExtractionOptions{}.h_fraction;
  features::ExtractionMode mode = features::ExtractionMode::kCandidates;
  double tolerance = eval::EvalOptions{}.tolerance_px;
  std::string summary;
  std::string json;
  std::string stage = "extraction";  // or "intra" (thesis 2.4), "track" (Chapter 3): label and score
  std::string profiles_dir = DefaultProfilesDir();
  int hold_frames = label::TrackerOptions{}.hold_frames;
  bool no_joined_feet = false;
  bool no_swap_repair = false;
  bool smooth = false;
};

int Fail(const char* what, const Status& s) {
  std::fprintf(stderr, "geomocap batch %s: error: %s\n", what, s.message().c_str());
  return kExitFailure;
}

// Runs `job` for every spec with a per-sequence line on stderr; returns the exit code.
int RunBatch(const char* what, const BatchArgs& a, const std::vector<pipeline::SequenceSpec>& specs,
             const std::function<Status(const pipeline::SequenceSpec&)>& job) {
  const auto start = std::chrono::steady_clock::now();
  pipeline::ParallelOptions po;
  po.jobs = a.jobs;
  const auto results = pipeline::RunParallel(
      specs.size(), [&](size_t i) { return job(specs[i]); }, po,
      [&](size_t done, size_t total, size_t i, const Status& s) {
        if (a.quiet && s.ok()) return;
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "[%zu/%zu %.1f s] %s %s%s%s\n", done, total, t, specs[i].name.c_str(),
                     s.ok() ? "ok" : "FAILED: ", s.ok() ? "" : s.message().c_str(), "");
      },
      [] { return Interrupted(); });
  size_t failed = 0;
  for (const Status& s : results) failed += s.ok() ? 0u : 1u;
  std::fprintf(stderr, "batch %s: %zu of %zu sequences ok%s\n", what, specs.size() - failed, specs.size(),
               failed ? ", failures above" : "");
  if (Interrupted()) return kExitInterrupted;
  return failed ? kExitFailure : kExitOk;
}

int RunBatchSynth(const BatchArgs& a) {
  auto specs = pipeline::LoadSequenceSpecs(a.manifests);
  if (!specs.ok()) return Fail("synth", specs.status());
  return RunBatch("synth", a, *specs, [&](const pipeline::SequenceSpec& spec) {
    return synth::RenderSequence(spec.options, fs::path(a.out) / spec.name, [](int, int) { return !Interrupted(); });
  });
}

struct EvalRow {
  std::string sequence;
  std::string view;
  eval::CandidateReport report;
  double ms_per_frame = 0;
};

std::string Percent(double v) {
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string SummaryMarkdown(const std::vector<EvalRow>& rows, const BatchArgs& a) {
  std::string md;
  char line[512];
  std::snprintf(line, sizeof line,
                "Extraction (%s mode, H = %.3g x silhouette height, region tolerance %.3g px): share of "
                "visible extremities reached by a candidate inside their region, %%.\n\n",
                a.mode == features::ExtractionMode::kIntra ? "intra" : "candidates", static_cast<double>(a.h_fraction), a.tolerance);
  md += line;
  md += "| sequence | view | frames | head | left hand | right hand | left foot | right foot | all | candidates outside regions % | candidates / frame | ms / frame |\n";
  md += "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const EvalRow& r : rows) {
    std::snprintf(line, sizeof line, "| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s | %.2f | %.3f |\n",
                  r.sequence.c_str(), r.view.c_str(), r.report.frames, Percent(r.report.labels[0].detected_percent).c_str(),
                  Percent(r.report.labels[1].detected_percent).c_str(), Percent(r.report.labels[2].detected_percent).c_str(),
                  Percent(r.report.labels[3].detected_percent).c_str(), Percent(r.report.labels[4].detected_percent).c_str(),
                  Percent(r.report.detected_percent).c_str(), Percent(r.report.outside_percent).c_str(),
                  r.report.mean_candidates_per_frame, r.ms_per_frame);
    md += line;
  }
  return md;
}

// --stage intra: the intra-image labeller (thesis 2.4) on every view, scored with the thesis's
// metric (eval::EvaluateTrack); one row per view, error rates per label like Table 2.3.
struct IntraRow {
  std::string sequence;
  std::string view;
  eval::EvalReport report;
  double mean_reliability = 0;
  double extraction_ms = 0;
  double skeleton_ms = 0;
};

std::string IntraSummaryMarkdown(const std::vector<IntraRow>& rows, const BatchArgs& a) {
  std::string md;
  char line[640];
  std::snprintf(line, sizeof line,
                "Intra-image labelling (thesis 2.4; H = %.3g x silhouette height, adaptive; region tolerance %.3g px): "
                "error rate %% = (label errors + missed detections) / frames.\n\n",
                static_cast<double>(a.h_fraction), a.tolerance);
  md += line;
  md += "| sequence | view | frames | head | left hand | right hand | left foot | right foot | average | class average | mean RC | extraction ms | skeleton ms |\n";
  md += "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const IntraRow& r : rows) {
    const auto& l = r.report.labels;
    std::snprintf(line, sizeof line, "| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s | %.2f | %.3f | %.3f |\n",
                  r.sequence.c_str(), r.view.c_str(), r.report.frames, Percent(l[0].error_rate_percent).c_str(),
                  Percent(l[1].error_rate_percent).c_str(), Percent(l[2].error_rate_percent).c_str(),
                  Percent(l[3].error_rate_percent).c_str(), Percent(l[4].error_rate_percent).c_str(),
                  Percent(r.report.average_error_rate_percent).c_str(),
                  Percent(r.report.average_class_error_rate_percent).c_str(), r.mean_reliability, r.extraction_ms,
                  r.skeleton_ms);
    md += line;
  }
  return md;
}

// Scores every rendered view of every sequence with `score_view` (which also writes the
// view's own outputs), in parallel; then prints the table `summary` makes and writes the
// summary and JSON files the options ask for. The stages differ only in those three parts.
template <typename Row>
int EvaluateViews(const BatchArgs& a,
                  const std::function<StatusOr<Row>(const pipeline::SequenceSpec& spec, const fs::path& view_dir,
                                                    const std::string& view)>& score_view,
                  const std::function<std::string(const std::vector<Row>&)>& summary,
                  const std::function<nlohmann::json(const Row&)>& json_row) {
  auto specs = pipeline::LoadSequenceSpecs(a.manifests);
  if (!specs.ok()) return Fail("eval", specs.status());
  std::mutex mutex;
  std::vector<std::vector<Row>> per_sequence(specs->size());
  const int code = RunBatch("eval", a, *specs, [&](const pipeline::SequenceSpec& spec) -> Status {
    const fs::path dir = fs::path(a.out) / spec.name;
    const auto views = pipeline::RenderedViews(dir);
    if (views.empty()) {
      return NotFoundError("'" + dir.string() + "' holds no rendered view (run geomocap batch synth first)");
    }
    std::vector<Row> rows;
    for (const std::string& view : views) {
      GEOMOCAP_ASSIGN_OR_RETURN(Row row, score_view(spec, dir / view, view));
      rows.push_back(std::move(row));
    }
    const size_t index = static_cast<size_t>(&spec - specs->data());
    std::lock_guard<std::mutex> lock(mutex);
    per_sequence[index] = std::move(rows);
    return Status::Ok();
  });
  std::vector<Row> rows;
  for (auto& r : per_sequence) rows.insert(rows.end(), r.begin(), r.end());
  const std::string md = summary(rows);
  std::fputs(md.c_str(), stdout);
  if (!a.summary.empty()) {
    if (Status s = WriteFileAtomically(a.summary, md); !s.ok()) return Fail("eval", s);
  }
  if (!a.json.empty()) {
    nlohmann::json j = nlohmann::json::array();
    for (const Row& r : rows) j.push_back(json_row(r));
    if (Status s = WriteFileAtomically(a.json, j.dump(2) + "\n"); !s.ok()) return Fail("eval", s);
  }
  return code;
}

int RunBatchEvalIntra(const BatchArgs& a) {
  pipeline::IntraLabelOptions options;
  options.extraction.h_fraction = a.h_fraction;
  eval::EvalOptions scoring;
  scoring.tolerance_px = a.tolerance;
  return EvaluateViews<IntraRow>(
      a,
      [&](const pipeline::SequenceSpec& spec, const fs::path& view_dir, const std::string& view) -> StatusOr<IntraRow> {
        GEOMOCAP_ASSIGN_OR_RETURN(pipeline::IntraEvalResult r, pipeline::EvaluateIntraLabelling(view_dir, options, scoring));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "track_intra.csv", r.track_csv));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "track_intra_eval.json", eval::FormatJson(r.report)));
        return IntraRow{spec.name, view, r.report, r.mean_reliability, r.extraction_ms_per_frame, r.skeleton_ms_per_frame};
      },
      [&](const std::vector<IntraRow>& rows) { return IntraSummaryMarkdown(rows, a); },
      [](const IntraRow& r) {
        return nlohmann::json{{"sequence", r.sequence}, {"view", r.view}, {"mean_reliability", r.mean_reliability},
                              {"report", nlohmann::json::parse(eval::FormatJson(r.report))}};
      });
}

// --stage track: the Bayesian tracker (thesis Chapter 3) with each sequence's profile.
struct TrackRow {
  std::string sequence;
  std::string view;
  std::string profile;
  eval::EvalReport report;
  pipeline::TrackEvalResult timing;  // without the track text
};

std::string TrackSummaryMarkdown(const std::vector<TrackRow>& rows, const BatchArgs& a) {
  std::string md;
  char line[720];
  std::snprintf(line, sizeof line,
                "Bayesian tracking (thesis 3; H = %.3g x silhouette height, every maximum; region tolerance %.3g px; "
                "hold %d frames, joined feet %s, swap repair %s, One Euro %s): error rate %% = (label errors + missed "
                "detections) / frames; '-' = not labelled by the profile.\n\n",
                static_cast<double>(a.h_fraction), a.tolerance, a.hold_frames, a.no_joined_feet ? "off" : "on",
                a.no_swap_repair ? "off" : "on", a.smooth ? "on" : "off");
  md += line;
  md += "| sequence | view | profile | frames | head | left hand | right hand | left foot | right foot | average | class average | "
        "extraction ms | measures ms | tracker ms |\n";
  md += "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const TrackRow& r : rows) {
    const auto& l = r.report.labels;
    std::snprintf(line, sizeof line, "| %s | %s | %s | %d | %s | %s | %s | %s | %s | %s | %s | %.3f | %.3f | %.4f |\n",
                  r.sequence.c_str(), r.view.c_str(), r.profile.c_str(), r.report.frames,
                  Percent(l[0].error_rate_percent).c_str(), Percent(l[1].error_rate_percent).c_str(),
                  Percent(l[2].error_rate_percent).c_str(), Percent(l[3].error_rate_percent).c_str(),
                  Percent(l[4].error_rate_percent).c_str(), Percent(r.report.average_error_rate_percent).c_str(),
                  Percent(r.report.average_class_error_rate_percent).c_str(), r.timing.extraction_ms_per_frame,
                  r.timing.measure_ms_per_frame, r.timing.tracker_ms_per_frame);
    md += line;
  }
  return md;
}

int RunBatchEvalTrack(const BatchArgs& a) {
  eval::EvalOptions scoring;
  scoring.tolerance_px = a.tolerance;
  std::mutex profiles_mutex;
  std::map<std::string, label::TrackingProfile> profiles;
  return EvaluateViews<TrackRow>(
      a,
      [&](const pipeline::SequenceSpec& spec, const fs::path& view_dir, const std::string& view) -> StatusOr<TrackRow> {
        const std::string& name = spec.profile;
        label::TrackingProfile profile;
        {
          std::lock_guard<std::mutex> lock(profiles_mutex);
          auto it = profiles.find(name);
          if (it == profiles.end()) {
            GEOMOCAP_ASSIGN_OR_RETURN(label::TrackingProfile loaded, pipeline::FindProfile(name, a.profiles_dir));
            it = profiles.emplace(name, std::move(loaded)).first;
          }
          profile = it->second;
        }
        pipeline::TrackLabelOptions options;
        options.extraction.h_fraction = a.h_fraction;
        options.tracker.profile = profile;
        options.tracker.hold_frames = a.hold_frames;
        options.tracker.joined_feet = !a.no_joined_feet;
        options.tracker.swap_repair = !a.no_swap_repair;
        options.tracker.smoothing.enabled = a.smooth;
        GEOMOCAP_ASSIGN_OR_RETURN(pipeline::TrackEvalResult r, pipeline::EvaluateTracking(view_dir, options, scoring));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "track_bayes.csv", r.track_csv));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "track_bayes_eval.json", eval::FormatJson(r.report)));
        r.track_csv.clear();
        return TrackRow{spec.name, view, name, r.report, std::move(r)};
      },
      [&](const std::vector<TrackRow>& rows) { return TrackSummaryMarkdown(rows, a); },
      [](const TrackRow& r) {
        return nlohmann::json{{"sequence", r.sequence}, {"view", r.view}, {"profile", r.profile},
                              {"labels", {{"detected", r.timing.detected}, {"tracked", r.timing.tracked}, {"inferred", r.timing.inferred}}},
                              {"report", nlohmann::json::parse(eval::FormatJson(r.report))}};
      });
}

int RunBatchEval(const BatchArgs& a) {
  if (a.stage == "intra") return RunBatchEvalIntra(a);
  if (a.stage == "track") return RunBatchEvalTrack(a);
  features::ExtractionOptions extraction;
  extraction.h_fraction = a.h_fraction;
  extraction.mode = a.mode;
  eval::EvalOptions scoring;
  scoring.tolerance_px = a.tolerance;
  return EvaluateViews<EvalRow>(
      a,
      [&](const pipeline::SequenceSpec& spec, const fs::path& view_dir, const std::string& view) -> StatusOr<EvalRow> {
        GEOMOCAP_ASSIGN_OR_RETURN(pipeline::ExtractionEvalResult r, pipeline::EvaluateExtraction(view_dir, extraction, scoring));
        std::string csv = std::string(io::kCandidatesCsvHeader) + "\n";
        for (const FrameCandidates& f : r.candidates) io::AppendCandidateRows(f, &csv);
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "candidates.csv", csv));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "candidates_eval.json", eval::FormatJson(r.report)));
        return EvalRow{spec.name, view, r.report, r.extraction_ms_per_frame};
      },
      [&](const std::vector<EvalRow>& rows) { return SummaryMarkdown(rows, a); },
      [](const EvalRow& r) {
        return nlohmann::json{{"sequence", r.sequence}, {"view", r.view}, {"ms_per_frame", r.ms_per_frame},
                              {"report", nlohmann::json::parse(eval::FormatJson(r.report))}};
      });
}

void AddCommon(CLI::App* cmd, BatchArgs* a) {
  cmd->add_option("--manifest", a->manifests, "Manifests: .json/.csv files, folders of them, or globs")->required();
  cmd->add_option("--out", a->out, "Folder of rendered sequences, one sub-folder per sequence name")->required();
  cmd->add_option("--jobs,-j", a->jobs, "Parallel jobs (default: all cores)");
  cmd->add_flag("--quiet,-q", a->quiet, "Report failures only");
}

}  // namespace

void AddBatchCommand(CLI::App& app, Runner* runner) {
  CLI::App* batch = app.add_subcommand("batch", "Many sequences from manifests, in parallel");
  batch->require_subcommand(1);
  auto s = std::make_shared<BatchArgs>();
  CLI::App* synth_cmd = batch->add_subcommand("synth", "Render every sequence of the manifests");
  AddCommon(synth_cmd, s.get());
  synth_cmd->callback([s, runner] { *runner = [s] { return RunBatchSynth(*s); }; });
  auto e = std::make_shared<BatchArgs>();
  CLI::App* eval_cmd = batch->add_subcommand("eval", "Extract candidates on every rendered view and score them");
  AddCommon(eval_cmd, e.get());
  eval_cmd->add_option("--h-fraction", e->h_fraction, "H as a fraction of the silhouette height")->capture_default_str();
  eval_cmd->add_option("--tolerance", e->tolerance, "Region tolerance, pixels")->capture_default_str();
  const std::map<std::string, features::ExtractionMode> modes{{"candidates", features::ExtractionMode::kCandidates},
                                                              {"intra", features::ExtractionMode::kIntra}};
  eval_cmd->add_option("--mode", e->mode, "candidates (all maxima) or intra (at most five)")
      ->transform(CLI::CheckedTransformer(modes, CLI::ignore_case));
  eval_cmd->add_option("--summary", e->summary, "Also write the summary table (Markdown) here");
  eval_cmd->add_option("--json", e->json, "Also write every report as JSON here");
  eval_cmd->add_option("--stage", e->stage,
                       "extraction (candidates, default), intra (label every frame, thesis 2.4) or track (the Bayesian "
                       "tracker, thesis 3, with each sequence's profile)")
      ->check(CLI::IsMember({"extraction", "intra", "track"}));
  eval_cmd->add_option("--profiles-dir", e->profiles_dir, "Where tracking profiles <name>.json live (--stage track)")
      ->capture_default_str();
  eval_cmd->add_option("--hold", e->hold_frames, "--stage track: hold a lost label up to N frames, flagged inferred")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  eval_cmd->add_flag("--no-joined-feet", e->no_joined_feet, "--stage track: never label both feet at one point");
  eval_cmd->add_flag("--no-swap-repair", e->no_swap_repair, "--stage track: no left/right repair after fusion");
  eval_cmd->add_flag("--smooth", e->smooth, "--stage track: One Euro filter on the output trajectories");
  eval_cmd->callback([e, runner] { *runner = [e] { return RunBatchEval(*e); }; });
}

}  // namespace geomocap::cli
