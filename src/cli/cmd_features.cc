// geomocap features: crucial-point candidates of a mask sequence, as CSV, with debug images.
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "common.h"
#include "mask_run.h"
#include "interrupt.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/core/progress.h"
#include "geomocap/features/debug_draw.h"
#include "geomocap/features/extractor.h"
#include "geomocap/io/candidates_csv.h"
#include "geomocap/io/measures_csv.h"
#include "geomocap/pipeline/track_labeller.h"
#include "geomocap/media/image_sequence.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;
using features::ExtractionMode;
using features::GeodesicMethod;
using features::GridMetric;
using features::StructuringElement;

struct FeaturesArgs {
  std::string masks;
  std::string out;
  std::string debug_dir;
  std::string measures;
  float h = 0.f;
  float h_fraction = features::ExtractionOptions{}.h_fraction;
  ExtractionMode mode = ExtractionMode::kCandidates;
  GeodesicMethod method = GeodesicMethod::kSlices;
  GridMetric metric = GridMetric::k4;
  StructuringElement element = StructuringElement::kSquare;
  int element_size = 3;
  bool quiet = false;
};

int Fail(const Status& status) { return cli::Fail("features", status); }

// Masks no segmentation of a person gives: too small for an outline to have extremities, or
// person everywhere (an inverted mask, or a segmentation that lost its background), whose only
// outline would be the image border.
constexpr int kMinMaskSidePx = 16;

Status CheckMaskHoldsASilhouette(const cv::Mat& mask, const fs::path& path) {
  if (mask.cols < kMinMaskSidePx || mask.rows < kMinMaskSidePx) {
    return DataError("mask '" + path.string() + "': " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
                     " pixels is too small to hold a silhouette (at least " + std::to_string(kMinMaskSidePx) + "x" +
                     std::to_string(kMinMaskSidePx) + ")");
  }
  if (cv::countNonZero(mask) == mask.cols * mask.rows) {
    return DataError("mask '" + path.string() + "': every pixel is person, the silhouette fills the whole image (an inverted mask, "
                     "or a segmentation that lost the background?)");
  }
  return Status::Ok();
}

int RunFeatures(const FeaturesArgs& args) {
  features::ExtractionOptions options;
  options.mode = args.mode;
  options.h_pixels = args.h;
  options.h_fraction = args.h_fraction;
  options.geodesic.method = args.method;
  options.geodesic.metric = args.metric;
  options.geodesic.element = args.element;
  options.geodesic.element_size = args.element_size;
  options.keep_distance_map = !args.debug_dir.empty();
  features::Extractor extractor(options);
  if (Status s = extractor.Validate(); !s.ok()) return Fail(s);

  MaskRun run;
  if (Status s = ListMaskRun(args.masks, args.out, args.debug_dir, &run); !s.ok()) return Fail(s);
  // The silhouette measures the tracker's prior maps need, as `geomocap track` computes them.
  AtomicFile* measures_csv = run.outputs.AddFile(args.measures, "--measures");
  if (Status s = run.Open(io::kCandidatesCsvHeader); !s.ok()) return Fail(s);
  media::MaskSequence& sequence = *run.sequence;
  AtomicFile& csv = *run.csv;
  pipeline::SilhouetteMeasurer measurer(pipeline::TrackLabelOptions{}.torso);
  if (measures_csv != nullptr) measures_csv->Write(std::string(io::kMeasuresCsvHeader) + "\n");
  std::string text;

  Progress progress("features", static_cast<long>(sequence.size()), args.quiet);
  cv::Mat mask;
  features::Candidates candidates;
  long total_candidates = 0;
  long frames_without_silhouette = 0;
  long frames_with_dropped = 0;
  long dropped_blobs = 0;
  long dropped_pixels = 0;
  for (size_t i = 0; i < sequence.size(); ++i) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ngeomocap features: interrupted after %zu frames; no output written\n", i);
      return kExitInterrupted;  // `csv` is abandoned: its temporary file goes away
    }
    if (Status s = sequence.Read(i, &mask); !s.ok()) return Fail(s);
    if (Status s = CheckMaskHoldsASilhouette(mask, sequence.path(i)); !s.ok()) return Fail(s);
    if (Status s = extractor.Run(mask, &candidates); !s.ok()) {
      return Fail(s.WithContext("mask '" + sequence.path(i).string() + "': "));
    }
    if (candidates.empty()) ++frames_without_silhouette;
    if (candidates.silhouette.dropped_components > 0) ++frames_with_dropped;
    dropped_blobs += candidates.silhouette.dropped_components;
    dropped_pixels += candidates.silhouette.dropped_area;
    const FrameCandidates frame = candidates.ToFrameCandidates(static_cast<int>(i));
    total_candidates += static_cast<long>(frame.candidates.size());
    text.clear();
    io::AppendCandidateRows(frame, &text);
    csv.Write(text);
    if (!args.measures.empty()) {
      io::FrameMeasures m;
      m.frame = static_cast<int>(i);
      if (measurer.Measure(candidates, &m.measures)) {
        text.clear();
        io::AppendMeasuresRow(m, &text);
        measures_csv->Write(text);
      }
    }
    if (!args.debug_dir.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "features_%05zu.png", i);
      const cv::Mat panel = features::DrawDebugPanel(candidates);
      if (Status s = media::WriteImageAtomically(fs::path(args.debug_dir) / name, panel); !s.ok()) return Fail(s);
      run.debug->Added(fs::path(args.debug_dir) / name);
    }
    progress.Update(static_cast<long>(i + 1));
  }
  // Empty masks are fine here and there (the person left), but a sequence with nobody in any
  // mask is a wrong folder or a failed segmentation: say so rather than write an empty table.
  if (frames_without_silhouette == static_cast<long>(sequence.size())) {
    return Fail(DataError("masks '" + args.masks + "': no silhouette in any of its " + std::to_string(sequence.size()) +
                          " masks (all empty: the wrong folder, or the person was not segmented)"));
  }
  // Both CSVs or neither.
  if (Status s = run.outputs.Commit(); !s.ok()) return Fail(s);
  progress.Finish(static_cast<long>(sequence.size()));
  if (!args.quiet) {
    std::fprintf(stderr, "features: %ld candidates in %zu frames -> %s\n", total_candidates, sequence.size(),
                 args.out.c_str());
    if (frames_without_silhouette > 0) {
      std::fprintf(stderr, "features: warning: %ld frames have no silhouette (empty mask)\n", frames_without_silhouette);
    }
    if (frames_with_dropped > 0) {
      std::fprintf(stderr, "features: %ld frames had extra blobs (%ld blobs, %ld pixels dropped); only the largest was kept\n",
                   frames_with_dropped, dropped_blobs, dropped_pixels);
    }
  }
  return kExitOk;
}

}  // namespace

void AddFeaturesCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<FeaturesArgs>();
  CLI::App* cmd = app.add_subcommand("features", "Crucial-point candidates of a mask sequence (thesis 2.3)");
  cmd->add_option("--masks", args->masks, "Directory of masks, a glob such as 'dir/*.png', or one file")->required();
  cmd->add_option("--out", args->out, "Output CSV: frame,index,x,y,intensity,contour_index")->required();
  cmd->add_option("--h", args->h, "H of the H-maxima filter in pixels (default: --h-fraction of the silhouette height)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--h-fraction", args->h_fraction, "H as a fraction of the silhouette height when --h is not given")
      ->check(CLI::Range(0.0001, 0.9999))
      ->capture_default_str();
  const std::map<std::string, ExtractionMode> modes{{"candidates", ExtractionMode::kCandidates},
                                                    {"intra", ExtractionMode::kIntra}};
  cmd->add_option("--mode", args->mode, "candidates: all maxima at fixed H; intra: raise H until at most 5 remain")
      ->transform(CLI::CheckedTransformer(modes, CLI::ignore_case));
  const std::map<std::string, GeodesicMethod> methods{{"slices", GeodesicMethod::kSlices},
                                                      {"exact", GeodesicMethod::kExact},
                                                      {"morph", GeodesicMethod::kMorphological}};
  cmd->add_option("--geodesic", args->method, "Geodesic algorithm: slices (O(N), default), exact, morph")
      ->transform(CLI::CheckedTransformer(methods, CLI::ignore_case));
  const std::map<std::string, GridMetric> metrics{{"4", GridMetric::k4}, {"8", GridMetric::k8},
                                                  {"chamfer", GridMetric::kChamfer34}};
  cmd->add_option("--metric", args->metric, "Step costs of --geodesic exact: 4, 8 or chamfer (3-4)")
      ->transform(CLI::CheckedTransformer(metrics, CLI::ignore_case));
  const std::map<std::string, StructuringElement> elements{{"square", StructuringElement::kSquare},
                                                           {"octagon", StructuringElement::kOctagon},
                                                           {"cross", StructuringElement::kCross}};
  cmd->add_option("--se", args->element, "Structuring element of --geodesic morph: square, octagon, cross")
      ->transform(CLI::CheckedTransformer(elements, CLI::ignore_case));
  cmd->add_option("--se-size", args->element_size, "Structuring element size (odd, >= 3)")->capture_default_str();
  cmd->add_option("--debug-dir", args->debug_dir, "Write a debug image per frame (geodesic map, f(p) and g(p))");
  cmd->add_option("--measures", args->measures,
                  "Also write the silhouette measures (CoG, height, head height limit, lowest row, torso angle) that "
                  "`geomocap track --candidates` needs");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress or summary on stderr");
  cmd->callback([args, runner] { *runner = [args] { return RunFeatures(*args); }; });
}

}  // namespace geomocap::cli
