// geomocap segment: a video, an image sequence or a camera -> person masks (a folder of PNGs or
// a lossless video), a per-frame report, and an optional side-by-side preview video.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "common.h"
#include "output_set.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/core/progress.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/media/video.h"
#include "geomocap/segment/segmenter.h"
#include "interrupt.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

struct SegmentArgs {
  std::string input;
  std::string out;
  std::string method = "gauss";
  std::string background;
  int background_frames = segment::SegmentOptions{}.background_frames;
  std::string preview;
  std::string report;
  int start = 0, end = -1, step = 1;
  std::string roi;
  bool no_shadows = false;
  double threshold = segment::WhtOptions{}.block_threshold;
  double adapt_rate = segment::SegmentOptions{}.adapt_rate;
  int open_radius = segment::CleanupOptions{}.open_radius_px;
  int close_radius = segment::CleanupOptions{}.close_radius_px;
  double learning_rate = segment::SegmentOptions{}.model_learning_rate;
  bool quiet = false;
};

int Fail(const Status& s) { return cli::Fail("segment", s); }

bool IsVideoPath(const std::string& p) {
  const std::string ext = fs::path(p).extension().string();
  return ext == ".avi" || ext == ".mkv" || ext == ".mp4" || ext == ".webm";
}

Status ParseRoi(const std::string& text, cv::Rect* roi) {
  if (text.empty()) return Status::Ok();
  std::istringstream in(text);
  char c1 = 0, c2 = 0, c3 = 0;
  if (!(in >> roi->x >> c1 >> roi->y >> c2 >> roi->width >> c3 >> roi->height) || c1 != ',' || c2 != ',' || c3 != ',' ||
      roi->width <= 0 || roi->height <= 0) {
    return InvalidArgumentError("--roi '" + text + "': expected x,y,width,height with a positive size");
  }
  return Status::Ok();
}

// Left: the frame with the silhouette's outline; right: the mask.
void Preview(const cv::Mat& bgr, const cv::Mat& mask, cv::Mat* out) {
  cv::Mat left = bgr.clone(), right;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(left, contours, -1, cv::Scalar(0, 255, 255), 1);
  cv::cvtColor(mask, right, cv::COLOR_GRAY2BGR);
  cv::hconcat(left, right, *out);
}

int RunSegment(const SegmentArgs& args) {
  segment::SegmentOptions options;
  if (!segment::ParseMethod(args.method, &options.method)) return Fail(InvalidArgumentError("unknown method '" + args.method + "'"));
  options.background_frames = args.background_frames;
  options.shadow.enabled = !args.no_shadows;
  options.wht.block_threshold = args.threshold;
  options.adapt_rate = args.adapt_rate;
  options.cleanup.open_radius_px = args.open_radius;
  options.cleanup.close_radius_px = args.close_radius;
  options.model_learning_rate = args.learning_rate;
  segment::Segmenter segmenter(options);
  if (Status s = segmenter.Validate(); !s.ok()) return Fail(s);
  media::FrameSourceOptions so;
  so.start = args.start;
  so.end = args.end;
  so.step = args.step;
  so.prefetch = 2;  // decode the next frames while this one is segmented and written
  if (Status s = ParseRoi(args.roi, &so.roi); !s.ok()) return Fail(s);
  auto opened = media::FrameSource::Open(args.input, so);
  if (!opened.ok()) return Fail(opened.status());
  media::FrameSource& source = **opened;
  const media::FrameSourceInfo& info = source.info();
  if (Status s = CheckFrameSize("'" + args.input + "'", info.size); !s.ok()) return Fail(s);
  // Every output checked before any work (none may be the input, a device, a folder where a
  // file goes) and committed at the end, all or none: a run that fails or is interrupted
  // removes the masks it wrote, and the folder when it made it.
  const bool video_out = IsVideoPath(args.out);
  OutputSet outputs;
  outputs.AddInput(args.input);
  outputs.AddInput(args.background);
  media::VideoWriter* mask_video = video_out ? outputs.AddVideo(args.out, "--out") : nullptr;
  OutputFolder* written = video_out ? nullptr : outputs.AddFolder(args.out, "--out");
  media::VideoWriter* preview_video = outputs.AddVideo(args.preview, "--preview");
  AtomicFile* report = outputs.AddFile(args.report, "--report");
  if (Status s = outputs.Open(); !s.ok()) return Fail(s);

  // The background: a plate, or the median of the first frames (kept, then segmented too).
  std::vector<cv::Mat> first;
  std::vector<int> first_index;
  if (!args.background.empty()) {
    cv::Mat plate = cv::imread(args.background, cv::IMREAD_COLOR);
    if (plate.empty()) return Fail(DataError("background '" + args.background + "': not a readable image file"));
    if (!so.roi.empty()) {
      if ((so.roi & cv::Rect(0, 0, plate.cols, plate.rows)) != so.roi) {
        return Fail(InvalidArgumentError("background '" + args.background + "': the crop is outside the image"));
      }
      plate = plate(so.roi).clone();
    }
    if (plate.size() != info.size) {
      return Fail(DataError("background '" + args.background + "': size " + std::to_string(plate.cols) + "x" + std::to_string(plate.rows) +
                            " differs from the input's " + std::to_string(info.size.width) + "x" + std::to_string(info.size.height)));
    }
    if (Status s = segmenter.SetBackground(plate); !s.ok()) return Fail(s);
  } else {
    for (int k = 0; k < args.background_frames; ++k) {
      cv::Mat f;
      int index = 0;
      auto more = source.Next(&f, &index);
      if (!more.ok()) return Fail(more.status());
      if (!*more) break;
      first.push_back(f);
      first_index.push_back(index);
    }
    if (Status s = segmenter.LearnBackground(first); !s.ok()) return Fail(s);
  }

  media::VideoWriterOptions vo;
  vo.fps = info.fps > 0 ? info.fps / args.step : 25;
  if (mask_video != nullptr) {
    if (Status s = mask_video->Open(args.out, info.size, vo); !s.ok()) return Fail(s);
  }
  if (preview_video != nullptr) {
    if (Status s = preview_video->Open(args.preview, cv::Size(info.size.width * 2, info.size.height), vo); !s.ok()) return Fail(s);
  }
  if (report != nullptr) report->Write("frame,area,x,y,width,height,missing,cut_by_border,merged,dropped_blobs,gain,shadow_pixels\n");

  const long expected = info.frame_count > 0 ? std::max(0L, (info.frame_count - args.start + args.step - 1) / args.step) : 0;
  Progress progress("segment", expected, args.quiet);
  cv::Mat frame, mask, picture;
  segment::FrameReport r;
  long done = 0, missing = 0, cut = 0, merged = 0;
  size_t replay = 0;
  for (;;) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ngeomocap segment: interrupted after %ld frames\n", done);
      return kExitInterrupted;
    }
    int index = 0;
    if (replay < first.size()) {
      frame = first[replay];
      index = first_index[replay];
      ++replay;
    } else {
      auto more = source.Next(&frame, &index);
      if (!more.ok()) return Fail(more.status());
      if (!*more) break;
    }
    if (Status s = segmenter.Apply(frame, index, &mask, &r); !s.ok()) return Fail(s.WithContext("'" + args.input + "': "));
    missing += r.missing ? 1 : 0;
    cut += r.cut_by_border ? 1 : 0;
    merged += r.merged ? 1 : 0;
    if (video_out) {
      if (Status s = mask_video->Write(mask); !s.ok()) return Fail(s);
    } else {
      char name[64];
      std::snprintf(name, sizeof name, "mask_%05d.png", index);
      if (Status s = media::WriteImageAtomically(fs::path(args.out) / name, mask); !s.ok()) return Fail(s);
      written->Added(fs::path(args.out) / name);
    }
    if (preview_video != nullptr) {
      Preview(frame, mask, &picture);
      if (Status s = preview_video->Write(picture); !s.ok()) return Fail(s);
    }
    if (report != nullptr) {
      char line[200];
      std::snprintf(line, sizeof line, "%d,%ld,%d,%d,%d,%d,%d,%d,%d,%ld,%.4f,%ld\n", index, r.area, r.box.x, r.box.y, r.box.width,
                    r.box.height, r.missing ? 1 : 0, r.cut_by_border ? 1 : 0, r.merged ? 1 : 0, r.dropped_blobs, r.gain, r.shadow_pixels);
      report->Write(line);
    }
    progress.Update(++done);
  }
  if (done == 0) return Fail(DataError("'" + args.input + "': no frame in the requested range"));
  if (Status s = outputs.Commit(); !s.ok()) return Fail(s);
  progress.Finish(done);
  for (const std::string& w : source.warnings()) Warn("segment", w);
  if (!args.quiet) {
    std::fprintf(stderr, "segment: %ld frames (%s, %s) -> %s; person missing in %ld, cut by the border in %ld, merged in %ld\n", done,
                 info.kind.c_str(), args.method.c_str(), args.out.c_str(), missing, cut, merged);
  }
  return kExitOk;
}

}  // namespace

void AddSegmentCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<SegmentArgs>();
  CLI::App* cmd = app.add_subcommand("segment", "Person masks from a video, an image sequence or a camera (thesis 2.2)");
  cmd->add_option("--input", args->input, "A video file, a folder or glob of images, or a camera index")->required();
  cmd->add_option("--out", args->out, "A folder for mask_NNNNN.png, or a lossless video (.avi .mkv)")->required();
  cmd->add_option("--method", args->method, "gauss (a Gaussian per pixel, colour and texture, hysteresis, temporal prior), wht (Walsh-Hadamard blocks), naive, mog2 or knn")
      ->check(CLI::IsMember({"gauss", "wht", "naive", "mog2", "knn"}))
      ->capture_default_str();
  cmd->add_option("--background", args->background, "A plate of the empty scene (else the median of the first frames)");
  cmd->add_option("--background-frames", args->background_frames, "Frames whose median is the background without a plate")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--threshold", args->threshold, "wht: block change threshold, grey levels")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--adapt-rate", args->adapt_rate, "gauss, wht, naive: background adaptation per frame where no one is (0: static)")
      ->capture_default_str();
  cmd->add_option("--open-radius", args->open_radius, "Clean-up: opening radius in pixels (removes specks; 0: off)")
      ->capture_default_str();
  cmd->add_option("--close-radius", args->close_radius, "Clean-up: closing radius in pixels (bridges cracks; 0: off)")
      ->capture_default_str();
  cmd->add_option("--learning-rate", args->learning_rate, "mog2, knn: model learning rate per frame")->capture_default_str();
  cmd->add_flag("--no-shadow-suppression", args->no_shadows, "Keep cast shadows as person");
  cmd->add_option("--preview", args->preview, "A side-by-side video: the frame with the outline, and the mask");
  cmd->add_option("--report", args->report,
                  "Per-frame CSV: area, box, missing, cut by the border, merged, dropped blobs, gain, shadow pixels");
  cmd->add_option("--start", args->start, "First frame index")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--end", args->end, "One past the last frame index (-1: to the end)")->capture_default_str();
  cmd->add_option("--step", args->step, "Every N-th frame")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--roi", args->roi, "Crop every frame: x,y,width,height");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress or summary on stderr");
  cmd->callback([args, runner] { *runner = [args] { return RunSegment(*args); }; });
}

}  // namespace geomocap::cli
