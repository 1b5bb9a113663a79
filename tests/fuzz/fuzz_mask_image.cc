// Image files as mask inputs: bytes -> a scratch .png -> media::MaskSequence (OpenCV's
// decoders, colour and 16-bit conversion, the size check against the sequence's first mask)
// -> the intra-image labeller. Decoding is bounded (OPENCV_IO_MAX_IMAGE_PIXELS) so that a
// header announcing a gigapixel image is refused rather than allocated.
#include <cstdint>
#include <cstdlib>

#include <opencv2/core.hpp>

#include "fuzz_util.h"
#include "geomocap/label/intra.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/pipeline/intra_labeller.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "4194304", 0);  // 2048 x 2048
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  static fuzz::ScratchFile file(".png");
  static pipeline::IntraLabeller intra{pipeline::IntraLabelOptions{}};
  if (!file.Write(data, size)) return 0;
  media::MaskSequence sequence({file.path(), file.path()});
  cv::Mat mask;
  label::LabelledFrame labelled;
  for (size_t i = 0; i < sequence.size(); ++i) {
    if (!sequence.Read(i, &mask).ok()) return 0;
    if (mask.type() != CV_8UC1) std::abort();  // the sequence promises 8-bit masks
    if (mask.total() <= 256 * 256 && !intra.Run(mask, static_cast<int>(i), &labelled).ok()) std::abort();
  }
  return 0;
}
