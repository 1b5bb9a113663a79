// Benchmark inputs shared by the programs in bench/: person-shaped masks of a chosen size.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace geomocap::bench {

// The capsule figure drawn natively in eight poses (0.75 of the image height).
std::vector<cv::Mat> FigureFrames(cv::Size size);

// The bundled sample masks (examples/sample_masks/masks) scaled to `size`.
std::vector<cv::Mat> SampleMaskFrames(cv::Size size);

}  // namespace geomocap::bench
