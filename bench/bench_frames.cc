#include "bench_frames.h"

#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomocap/media/image_sequence.h"
#include "geomocap/synth/stick_figure.h"

namespace geomocap::bench {

std::vector<cv::Mat> FigureFrames(cv::Size size) {
  std::vector<cv::Mat> frames;
  for (const char* name : {"stand", "star", "t_pose", "wave", "arms_up", "jump", "kick", "crouch"}) {
    synth::StickFigurePose pose;
    synth::NamedStickFigurePose(name, &pose);
    synth::StickFigureGeometry g;
    g.height_px = 0.75 * size.height;
    g.pelvis = {size.width / 2.0, size.height * 0.55};
    cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
    synth::DrawStickFigure(pose, g, &m);
    frames.push_back(m);
  }
  return frames;
}

std::vector<cv::Mat> SampleMaskFrames(cv::Size size) {
  std::vector<cv::Mat> frames;
  auto files = media::ListImageFiles(std::string(GEOMOCAP_SOURCE_DIR) + "/examples/sample_masks/masks");
  if (!files.ok()) return frames;
  for (const auto& f : *files) {
    cv::Mat m = cv::imread(f.string(), cv::IMREAD_GRAYSCALE), scaled;
    if (m.empty()) continue;
    cv::resize(m, scaled, size, 0, 0, cv::INTER_NEAREST);
    frames.push_back(scaled);
  }
  return frames;
}

LoopingReader::LoopingReader(const std::filesystem::path& video, int prefetch) : video_(video) { options_.prefetch = prefetch; }

bool LoopingReader::Next(benchmark::State& state, cv::Mat* frame) {
  int index = 0;
  if (source_) {
    auto more = source_->Next(frame, &index);
    if (more.ok() && *more) return true;
  }
  state.PauseTiming();
  source_.reset();
  auto opened = media::FrameSource::Open(video_.string(), options_);
  if (opened.ok()) source_ = std::move(*opened);
  state.ResumeTiming();
  if (!source_) return false;
  auto more = source_->Next(frame, &index);
  return more.ok() && *more;
}

}  // namespace geomocap::bench
