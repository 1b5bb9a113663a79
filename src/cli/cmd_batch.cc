// geomocap batch synth|eval: many benchmark sequences from manifests, in parallel on all cores;
// geomocap batch capture: many videos, each captured in-process by the capture command's own
// code (pipeline::Capture) on a pool of workers, resumable and shardable. One sequence's or
// video's failure is reported and the others carry on; the exit code says whether all succeeded.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture_command.h"
#include "capture_manifest.h"
#include "batch_job.h"
#include "capture_table.h"
#include "commands.h"
#include "common.h"
#include "file_hash.h"
#include "output_set.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/core/progress.h"
#include "geomocap/eval/report_format.h"
#include "geomocap/evaluation/intra_eval.h"
#include "geomocap/evaluation/track_eval.h"
#include "geomocap/io/candidates_csv.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/evaluation/batch_tables.h"
#include "geomocap/evaluation/extraction_eval.h"
#include "geomocap/pipeline/intra_labeller.h"
#include "geomocap/pipeline/track_labeller.h"
#include "geomocap/pipeline/parallel.h"
#include "geomocap/pipeline/sequence_spec.h"
#include "interrupt.h"

#ifndef GEOMOCAP_VERSION
#define GEOMOCAP_VERSION "unknown"
#endif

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
  bool sequence = false;  // --stage track: the whole sequence at once instead of frame by frame
};

int Fail(const char* what, const Status& s) { return cli::Fail(std::string("batch ") + what, s); }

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
                     s.ok() ? "ok" : "FAILED: ", s.ok() ? "" : CutMessage(s.message()).c_str(), "");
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

// A candidate dump as io::ReadCandidatesCsv reads it.
std::string CandidatesCsv(const std::vector<FrameCandidates>& frames) {
  std::string csv = std::string(io::kCandidatesCsvHeader) + "\n";
  for (const FrameCandidates& f : frames) io::AppendCandidateRows(f, &csv);
  return csv;
}

using EvalRow = pipeline::ExtractionTableRow;
using IntraRow = pipeline::IntraTableRow;
using TrackRow = pipeline::TrackTableRow;

// The tables' captions: the options the rows were measured with.
pipeline::BatchTableSettings TableSettings(const BatchArgs& a) {
  pipeline::BatchTableSettings t;
  t.mode = a.mode;
  t.h_fraction = a.h_fraction;
  t.tolerance_px = a.tolerance;
  t.hold_frames = a.hold_frames;
  t.joined_feet = !a.no_joined_feet;
  t.swap_repair = !a.no_swap_repair;
  t.smooth = a.smooth;
  t.sequence = a.sequence;
  return t;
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
  // The summary files checked before any work, written together at the end.
  OutputSet outputs;
  for (const std::string& manifest : a.manifests) outputs.AddInput(manifest);
  AtomicFile* summary_file = outputs.AddFile(a.summary, "--summary");
  AtomicFile* json_file = outputs.AddFile(a.json, "--json");
  if (Status s = outputs.Open(); !s.ok()) return Fail("eval", s);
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
  if (summary_file != nullptr) summary_file->Write(md);
  if (json_file != nullptr) {
    nlohmann::json j = nlohmann::json::array();
    for (const Row& r : rows) j.push_back(json_row(r));
    json_file->Write(j.dump(2) + "\n");
  }
  if (Status s = outputs.Commit(); !s.ok()) return Fail("eval", s);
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
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "track_intra.candidates.csv", CandidatesCsv(r.candidates)));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "track_intra_eval.json", eval::FormatJson(r.report)));
        return IntraRow{spec.name, view, r.report, r.mean_reliability, r.extraction_ms_per_frame, r.skeleton_ms_per_frame,
                        !spec.options.noise.IsIdentity()};
      },
      [&](const std::vector<IntraRow>& rows) { return pipeline::IntraSummaryMarkdown(rows, TableSettings(a)); },
      [](const IntraRow& r) {
        return nlohmann::json{{"sequence", r.sequence}, {"view", r.view}, {"mean_reliability", r.mean_reliability},
                              {"report", nlohmann::json::parse(eval::FormatJson(r.report))}};
      });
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
        options.sequence = a.sequence;
        if (a.no_joined_feet) options.sequence_options.joined_feet = 0;
        GEOMOCAP_ASSIGN_OR_RETURN(pipeline::TrackEvalResult r, pipeline::EvaluateTracking(view_dir, options, scoring));
        // One set of files per labeller, so that evaluating one never overwrites the other's.
        const std::string stem = a.sequence ? "track_sequence" : "track_bayes";
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / (stem + ".csv"), r.track_csv));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / (stem + ".candidates.csv"), CandidatesCsv(r.candidates)));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / (stem + "_eval.json"), eval::FormatJson(r.report)));
        r.track_csv.clear();
        r.candidates.clear();
        return TrackRow{spec.name, view, name, r.report, std::move(r), !spec.options.noise.IsIdentity()};
      },
      [&](const std::vector<TrackRow>& rows) { return pipeline::TrackSummaryMarkdown(rows, TableSettings(a)); },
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
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "candidates.csv", CandidatesCsv(r.candidates)));
        GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view_dir / "candidates_eval.json", eval::FormatJson(r.report)));
        return EvalRow{spec.name, view, r.report, r.extraction_ms_per_frame, !spec.options.noise.IsIdentity()};
      },
      [&](const std::vector<EvalRow>& rows) { return pipeline::ExtractionSummaryMarkdown(rows, TableSettings(a)); },
      [](const EvalRow& r) {
        return nlohmann::json{{"sequence", r.sequence}, {"view", r.view}, {"ms_per_frame", r.ms_per_frame},
                              {"report", nlohmann::json::parse(eval::FormatJson(r.report))}};
      });
}

// ---------------------------------------------------------------------------------------------
// batch capture: many videos, each captured in-process (RunCapture, the command's own code, on
// a worker of a pool: an error or an exception is that clip's failure and the others go on),
// resumable through a content-hash stamp per clip, shardable across array jobs by sorted index.

struct CaptureBatchArgs {
  std::string manifest, folder, out, shard;
  int jobs = 0;
  bool force = false;
  bool quiet = false;
  std::vector<std::string> capture_options;  // after "--", given to every job
};


// One clip's plan: its capture command line, the stamp it must match.
struct ClipPlan {
  std::vector<std::string> args;  // geomocap capture's, without the program and subcommand names
  std::string hash;  // hex XXH64 over the version, the videos' bytes and the options (and their files)
  nlohmann::json stamp;
  long expected_frames = 0;  // the container's count, for the progress line
  bool run = false;
};

// One clip's capture on the calling thread, as `geomocap capture TOKENS` runs it, its messages
// into `log`; Ctrl-C or SIGTERM stop it between frames. Returns the command's exit code and,
// on a failure, its message in `error` (an exception is one: reported, not fatal to the batch).
int CaptureInProcess(const std::vector<std::string>& tokens, std::FILE* log, std::string* error) {
  auto fail = [&](const std::string& message, int code) {
    *error = message;
    cli::Fail("capture", InvalidArgumentError(message), log);
    return code;
  };
  try {
    auto args = ParseCaptureArgs(tokens);
    if (!args.ok()) return fail(args.status().message(), kExitUsage);
    CaptureConsole console;
    console.out = log;
    console.cancelled = [] { return Interrupted(); };
    console.error = error;
    return RunCapture(*args, console);
  } catch (const std::exception& e) {
    return fail(std::string("exception: ") + e.what(), kExitFailure);
  }
}


// One clip's plan: its videos there, its options merged with the shared ones, its stamp (an
// XXH64 of the version, the videos' bytes, the options and the files they name), its capture
// command line; skipped (`*outcome`) when its stamp and outputs are there already.
Status PlanClip(const CaptureItem& item, const std::vector<std::vector<std::string>>& shared, const fs::path& out, bool force,
                ClipPlan* plan_out, ClipOutcome* outcome) {
  const std::string version = GEOMOCAP_VERSION;
  std::error_code fe;
  ClipPlan& plan = *plan_out;
  for (const fs::path& v : {item.front, item.side}) {
    if (!v.empty() && !fs::is_regular_file(v)) return NotFoundError("video '" + v.string() + "' not found (" + item.origin + ")");
  }
  auto groups = GroupOptions(item.options);
  if (!groups.ok()) return groups.status();
  const std::vector<std::string> options = MergeOptions(shared, *groups);
  Xxh64 h;
  h.Update("geomocap batch capture stamp 1\n");
  h.Update(version + "\n");
  nlohmann::json inputs = nlohmann::json::object();
  for (const auto& [role, video] : {std::pair{"front", item.front}, {"side", item.side}}) {
    if (video.empty()) continue;
    GEOMOCAP_ASSIGN_OR_RETURN(uint64_t v, HashFile(video));
    h.Update(std::string(role) + " " + Hex64(v) + "\n");
    inputs[role] = {{"path", video.string()}, {"xxh64", Hex64(v)}};
  }
  nlohmann::json files = nlohmann::json::object();
  for (const std::string& o : options) {
    h.Update(o);
    h.Update("\0", 1);
    // An option naming a file (a background plate, a target rig): its bytes count too.
    const std::string value = LooksLikeOption(o) ? (o.find('=') != std::string::npos ? o.substr(o.find('=') + 1) : "") : o;
    if (!value.empty() && fs::is_regular_file(value, fe)) {
      GEOMOCAP_ASSIGN_OR_RETURN(uint64_t v, HashFile(value));
      h.Update(Hex64(v));
      files[value] = Hex64(v);
    }
  }
  plan.hash = Hex64(h.Digest());
  plan.stamp = {{"version", 1}, {"geomocap", version}, {"hash", plan.hash}, {"inputs", inputs}, {"options", options}, {"option_files", files}};
  const ClipPaths paths = PathsFor(out, item.name);
  plan.args = {item.front.string()};
  if (!item.side.empty()) plan.args.insert(plan.args.end(), {"--side", item.side.string()});
  plan.args.insert(plan.args.end(), options.begin(), options.end());
  plan.args.insert(plan.args.end(), {"-o", paths.bvh.string(), "--glb", paths.glb.string(), "--report", paths.report.string()});
  if (!force) {
    std::ifstream in(paths.done);
    const nlohmann::json stamp = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    const bool outputs = fs::is_regular_file(paths.bvh, fe) && fs::is_regular_file(paths.glb, fe) && fs::is_regular_file(paths.report, fe);
    if (outputs && stamp.is_object() && stamp.value("hash", "") == plan.hash) {
      outcome->state = ClipOutcome::State::kSkipped;
      ReadReportFigures(paths.report, outcome);
      return Status::Ok();
    }
  }
  plan.run = true;
  media::FrameSourceOptions so;
  if (auto source = media::FrameSource::Open(item.front.string(), so); source.ok()) plan.expected_frames = std::max(0L, (*source)->info().frame_count);
  return Status::Ok();
}

// Captures one clip in-process (its log NAME.log: the command line, then the capture's
// messages); on success writes its stamp NAME.done, on failure or interruption leaves only the
// log. `*outcome` says which.
Status CaptureClip(const CaptureItem& item, const ClipPlan& plan, const fs::path& out, const std::string& exe, ClipOutcome* outcome) {
  ClipOutcome& o = *outcome;
  const ClipPaths paths = PathsFor(out, item.name);
  std::error_code e;
  fs::remove(paths.done, e);  // from here on the old outputs are no longer vouched for
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(std::fopen(paths.log.c_str(), "we"), &std::fclose);
  if (!log) return IoError("'" + paths.log.string() + "': cannot write the log");
  std::string echo = "$ " + ShellQuote(exe) + " capture";
  for (const std::string& arg : plan.args) echo += " " + ShellQuote(arg);
  std::fprintf(log.get(), "%s\n", echo.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  const int code = CaptureInProcess(plan.args, log.get(), &o.error);
  log.reset();
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (code == kExitOk) {
    if (!fs::is_regular_file(paths.bvh, e) || !fs::is_regular_file(paths.glb, e) || !fs::is_regular_file(paths.report, e)) {
      o.state = ClipOutcome::State::kFailed;
      o.error = "the capture succeeded but did not write all of " + paths.bvh.filename().string() + ", .glb, .report.json";
    } else {
      ReadReportFigures(paths.report, &o);
      nlohmann::json stamp = plan.stamp;
      stamp["frames"] = o.frames;
      stamp["seconds"] = o.seconds;
      if (Status s = WriteFileAtomically(paths.done, stamp.dump(1) + "\n"); !s.ok()) {
        o.state = ClipOutcome::State::kFailed;
        o.error = s.message();
      } else {
        o.state = ClipOutcome::State::kDone;
        return Status::Ok();
      }
    }
  } else if (code == kExitInterrupted) {
    o.state = ClipOutcome::State::kInterrupted;
  } else {
    o.state = ClipOutcome::State::kFailed;
    if (o.error.empty()) o.error = "exit code " + std::to_string(code) + ", no message";
  }
  RemoveJobLeftovers(out, item.name);
  return o.state == ClipOutcome::State::kInterrupted ? CancelledError("interrupted") : DataError(o.error);
}

int BatchCaptureUsage(const std::string& message) { return Usage("batch capture", InvalidArgumentError(message)); }

int RunBatchCapture(const CaptureBatchArgs& a) {
  if (a.manifest.empty() == a.folder.empty()) return BatchCaptureUsage("give either --manifest FILE or --folder DIR");
  size_t shard = 0, shards = 1;
  if (!a.shard.empty() && !ParseShard(a.shard, &shard, &shards)) {
    return BatchCaptureUsage("--shard '" + a.shard + "': expected i/N with 0 <= i < N (0-based, e.g. 0/4 ... 3/4)");
  }
  auto shared = GroupOptions(a.capture_options);
  if (!shared.ok()) return BatchCaptureUsage(shared.status().message());
  auto listed = a.manifest.empty() ? ListCaptureFolder(a.folder) : LoadCaptureManifest(a.manifest);
  if (!listed.ok()) return Fail("capture", listed.status());
  std::vector<CaptureItem> all = std::move(*listed);
  std::sort(all.begin(), all.end(), [](const CaptureItem& x, const CaptureItem& y) { return x.name < y.name; });
  for (size_t k = 1; k < all.size(); ++k) {
    if (all[k].name == all[k - 1].name) {
      return Fail("capture", DataError("clip name '" + all[k].name + "' used twice: " + all[k - 1].origin + " and " + all[k].origin));
    }
  }
  std::vector<CaptureItem> items;
  for (size_t k = 0; k < all.size(); ++k) {
    if (k % shards == shard) items.push_back(std::move(all[k]));
  }
  const fs::path out = fs::absolute(a.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) return Fail("capture", IoError("--out '" + a.out + "': cannot create the folder"));
  // What an earlier batch killed outright (SIGKILL, a power cut) left behind: its temporary
  // files, which no run would ever remove otherwise. Those of running processes stay.
  const std::vector<fs::path> stale = RemoveStaleTemporaries(out);
  if (!stale.empty() && !a.quiet) {
    std::fprintf(stderr, "batch capture: removed %zu temporary file(s) left in %s by processes that no longer run\n", stale.size(),
                 out.c_str());
  }

  // Plan (in parallel: hashing reads every video): which clips are done already.
  const std::string exe = ExecutablePath();
  std::vector<ClipOutcome> outcomes(items.size());
  std::vector<ClipPlan> plans(items.size());
  pipeline::ParallelOptions po;
  po.jobs = a.jobs;
  auto plan_one = [&](size_t i) { return PlanClip(items[i], *shared, out, a.force, &plans[i], &outcomes[i]); };
  const std::vector<Status> planned = pipeline::RunParallel(items.size(), plan_one, po, {}, [] { return Interrupted(); });
  long total_frames = 0;
  size_t to_run = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    if (!planned[i].ok() && planned[i].code() != StatusCode::kCancelled) {
      outcomes[i].state = ClipOutcome::State::kFailed;
      outcomes[i].error = planned[i].message();
      std::fprintf(stderr, "batch capture: %s FAILED: %s\n", items[i].name.c_str(), CutMessage(planned[i].message()).c_str());
    }
    if (plans[i].run) {
      ++to_run;
      total_frames += plans[i].expected_frames;
    }
  }
  const size_t skipped = static_cast<size_t>(std::count_if(outcomes.begin(), outcomes.end(), [](const ClipOutcome& o) { return o.state == ClipOutcome::State::kSkipped; }));
  if (!a.quiet) {
    std::fprintf(stderr, "batch capture: %zu clip(s)%s: %zu to capture, %zu done before (skipped)\n", items.size(),
                 shards > 1 ? (" in shard " + a.shard + " of " + std::to_string(all.size())).c_str() : "", to_run, skipped);
  }

  // Run: one capture per clip on this process's workers, `jobs` at once.
  std::vector<size_t> run_index;
  for (size_t i = 0; i < items.size(); ++i) {
    if (plans[i].run) run_index.push_back(i);
  }
  const bool tty = ::isatty(::fileno(stderr)) == 1;
  Progress progress("batch capture", total_frames, a.quiet);
  long frames_done = 0;
  const auto start = std::chrono::steady_clock::now();
  auto run_one = [&](size_t r) { return CaptureClip(items[run_index[r]], plans[run_index[r]], out, exe, &outcomes[run_index[r]]); };
  pipeline::RunParallel(
      run_index.size(), run_one, po,
      [&](size_t done, size_t total, size_t r, const Status& s) {
        const size_t i = run_index[r];
        ClipOutcome& o = outcomes[i];
        if (o.state == ClipOutcome::State::kNotStarted) {
          if (s.code() == StatusCode::kCancelled) return;  // interrupted before it began
          o.state = ClipOutcome::State::kFailed;          // the job threw
          o.error = s.message();
        }
        if (o.state == ClipOutcome::State::kDone) frames_done += std::max(0L, o.frames);
        if (o.state == ClipOutcome::State::kFailed) frames_done += plans[i].expected_frames;  // no longer to do
        if (!a.quiet || (!s.ok() && s.code() != StatusCode::kCancelled)) {
          const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          std::string what = s.ok() ? "done, " + Figure(o.frames) + " frames in " + Seconds(o.seconds) + " s"
                             : o.state == ClipOutcome::State::kInterrupted ? "interrupted"
                                                                           : "FAILED: " + CutMessage(o.error) + " (see " + PathsFor(out, items[i].name).log.string() + ")";
          std::fprintf(stderr, "%s[%zu/%zu %.1f s] %s %s\n", tty && !a.quiet ? "\r\033[K" : "", done, total, t, items[i].name.c_str(), what.c_str());
        }
        progress.Update(frames_done);
      },
      [] { return Interrupted(); });
  if (!run_index.empty()) progress.Finish(frames_done);

  const std::string table = CaptureTable(items, outcomes);
  std::fputs(table.c_str(), stdout);
  std::fflush(stdout);
  if (Interrupted()) {
    std::fprintf(stderr, "batch capture: interrupted; finished clips kept, unfinished ones left no output (rerun to resume)\n");
    return kExitInterrupted;
  }
  const bool failed = std::any_of(outcomes.begin(), outcomes.end(), [](const ClipOutcome& o) { return o.state == ClipOutcome::State::kFailed; });
  return failed ? kExitFailure : kExitOk;
}

void AddCommon(CLI::App* cmd, BatchArgs* a) {
  cmd->add_option("--manifest", a->manifests, "Manifests: .json/.csv files, folders of them, or globs")->required();
  cmd->add_option("--out", a->out, "Folder of rendered sequences, one sub-folder per sequence name")->required();
  cmd->add_option("--jobs,-j", a->jobs, "Parallel jobs (default: all cores)");
  cmd->add_flag("--quiet,-q", a->quiet, "Report failures only");
}

}  // namespace

void AddBatchCommand(CLI::App& app, Runner* runner) {
  CLI::App* batch = app.add_subcommand("batch", "Many sequences or videos, in parallel: synth and eval benchmark manifests, capture videos");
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
  eval_cmd->add_option("--hold", e->hold_frames, "--stage track, frame by frame: hold a lost label up to N frames, flagged inferred")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  eval_cmd->add_flag("--no-joined-feet", e->no_joined_feet, "--stage track: never label both feet at one point");
  eval_cmd->add_flag("--no-swap-repair", e->no_swap_repair, "--stage track, frame by frame: no left/right repair after fusion");
  eval_cmd->add_flag("--smooth", e->smooth, "--stage track, frame by frame: One Euro filter on the output trajectories");
  eval_cmd->add_flag("--sequence", e->sequence, "--stage track: label the whole sequence at once (label/sequence.h) instead of frame by frame");
  eval_cmd->callback([e, runner] { *runner = [e] { return RunBatchEval(*e); }; });

  auto c = std::make_shared<CaptureBatchArgs>();
  CLI::App* capture_cmd = batch->add_subcommand(
      "capture", "Capture many videos (geomocap capture each, in-process, --jobs at once), resumable and shardable");
  capture_cmd->footer(std::string(kCaptureManifestHelp) +
                      "\nExit status: 0 all clips of this shard done or skipped, 1 any FAILED, 2 usage, 130 interrupted.\n"
                      "Example: geomocap batch capture --folder takes --out clips --jobs 4 -- --target unity --height 1.8");
  capture_cmd->add_option("--manifest", c->manifest, "Manifest of clips (tab-separated, see below)");
  capture_cmd->add_option("--folder", c->folder, "Every video in this folder (mp4 avi mkv webm mov), one clip each, named after the file");
  capture_cmd->add_option("--out", c->out, "Folder for the clips' outputs: NAME.bvh .glb .report.json .log .done")->required();
  capture_cmd->add_option("--jobs,-j", c->jobs, "Captures at once (default: all cores)")->check(CLI::Range(0, 1024));
  capture_cmd->add_option("--shard", c->shard,
                          "i/N, 0-based: take only the clips whose index k in name order has k % N == i (cluster array jobs)");
  capture_cmd->add_flag("--force", c->force, "Capture every clip again, even those done before");
  capture_cmd->add_flag("--quiet,-q", c->quiet, "No progress; failures and the summary table only");
  capture_cmd->add_option("capture-options", c->capture_options,
                          "After '--': options given to every capture (geomocap capture --help), e.g. -- --target unity --height 1.8");
  capture_cmd->callback([c, runner] { *runner = [c] { return RunBatchCapture(*c); }; });
}

}  // namespace geomocap::cli
