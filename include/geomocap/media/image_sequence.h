// Reading mask and frame sequences from a directory or a glob pattern (OpenCV codecs).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"

namespace geomocap::media {

// The image files named by `dir_or_glob`, in natural order ("f2.png" before "f10.png"):
//  - a directory: every file in it with an image extension (png, jpg, jpeg, bmp, tif, tiff,
//    pgm, ppm, pbm, webp), case-insensitive;
//  - a pattern whose last component holds '*', '?' or '[': the matching files of its directory;
//  - a single file.
// Errors: nothing matches (naming the pattern), the directory does not exist.
StatusOr<std::vector<std::filesystem::path>> ListImageFiles(const std::string& dir_or_glob);

// Natural ordering of file names: digit runs compare by value.
bool NaturalLess(const std::string& a, const std::string& b);

// Reads masks one by one and checks that they form one sequence: every file decodes as an
// image and all have the size of the first. Colour or 16-bit files are accepted and turned
// into CV_8UC1 masks (non-zero = person).
class MaskSequence {
 public:
  explicit MaskSequence(std::vector<std::filesystem::path> files) : files_(std::move(files)) {}

  size_t size() const { return files_.size(); }
  const std::filesystem::path& path(size_t i) const { return files_[i]; }

  // Reads frame i into `mask` (reusing its buffer). Errors name the file: unreadable, not an
  // image, or a size other than the sequence's.
  Status Read(size_t i, cv::Mat* mask);

 private:
  std::vector<std::filesystem::path> files_;
  cv::Size size_;
  cv::Mat decoded_;
  cv::Mat planes_;
};

// Writes an image through a temporary file renamed into place (the format follows the
// extension of `path`). Errors name the file.
Status WriteImageAtomically(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace geomocap::media
