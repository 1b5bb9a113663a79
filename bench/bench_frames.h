// Benchmark inputs shared by the programs in bench/: person-shaped masks of a chosen size, and
// a video read frame after frame for as long as a benchmark runs.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "geomocap/media/frame_source.h"

namespace geomocap::bench {

// The capsule figure drawn natively in eight poses (0.75 of the image height).
std::vector<cv::Mat> FigureFrames(cv::Size size);

// The bundled sample masks (examples/sample_masks/masks) scaled to `size`.
std::vector<cv::Mat> SampleMaskFrames(cv::Size size);

// The next frame of `video`, reopening it (untimed) at its end. `prefetch` as
// media::FrameSourceOptions: frames decoded ahead on a second thread.
class LoopingReader {
 public:
  LoopingReader(const std::filesystem::path& video, int prefetch);
  // False when the video cannot be opened or decodes no frame.
  bool Next(benchmark::State& state, cv::Mat* frame);

 private:
  std::filesystem::path video_;
  media::FrameSourceOptions options_;
  std::unique_ptr<media::FrameSource> source_;
};

}  // namespace geomocap::bench
