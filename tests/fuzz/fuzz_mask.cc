// Masks into the extraction and labelling stages: the first two bytes give the width and the
// height (1..128), the rest fills up to three frames of that size bit by bit (a set bit is a
// person pixel), so that shapes of every kind reach features::Extractor, the intra-image
// labeller (skeleton, pruning, classification) and the Bayesian tracker over consecutive
// frames.
#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include <opencv2/core.hpp>

#include "geomocap/label/bayes.h"
#include "geomocap/label/intra.h"
#include "geomocap/pipeline/intra_labeller.h"
#include "geomocap/pipeline/track_labeller.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  if (size < 3) return 0;
  const int width = 1 + data[0] % 128;
  const int height = 1 + data[1] % 128;
  const uint8_t* bits = data + 2;
  const size_t nbits = (size - 2) * 8;
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  const int frames = static_cast<int>(std::clamp<size_t>(nbits / pixels, 1, 3));

  static pipeline::IntraLabeller intra{pipeline::IntraLabelOptions{}};
  pipeline::TrackLabeller track{pipeline::TrackLabelOptions{}};  // fresh state per input
  cv::Mat mask(height, width, CV_8UC1);
  label::LabelledFrame labelled;
  label::TrackedFrame tracked;
  size_t bit = 0;
  for (int f = 0; f < frames; ++f) {
    for (int y = 0; y < height; ++y) {
      uint8_t* row = mask.ptr<uint8_t>(y);
      for (int x = 0; x < width; ++x, ++bit) {
        const size_t b = bit % nbits;  // a short input repeats its bits
        row[x] = (bits[b / 8] >> (b % 8)) & 1 ? 255 : 0;
      }
    }
    if (!intra.Run(mask, f, &labelled).ok()) std::abort();  // any CV_8UC1 mask is valid
    if (!track.Run(mask, f, &tracked).ok()) std::abort();
  }
  return 0;
}
