#include "geomocap/media/image_sequence.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomocap/core/atomic_file.h"

namespace geomocap::media {
namespace {

bool HasImageExtension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static constexpr const char* kExtensions[] = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff",
                                                ".pgm", ".ppm", ".pbm", ".webp"};
  return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ext == e; });
}

bool IsPattern(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

}  // namespace

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      size_t ei = i, ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      // Compare by value without overflow: strip leading zeros, then length, then digits.
      size_t si = i, sj = j;
      while (si + 1 < ei && a[si] == '0') ++si;
      while (sj + 1 < ej && b[sj] == '0') ++sj;
      if (ei - si != ej - sj) return ei - si < ej - sj;
      const int c = a.compare(si, ei - si, b, sj, ej - sj);
      if (c != 0) return c < 0;
      if (ei - i != ej - j) return ei - i < ej - j;  // fewer leading zeros first
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

StatusOr<std::vector<std::filesystem::path>> ListImageFiles(const std::string& dir_or_glob) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  std::error_code ec;
  const fs::path given(dir_or_glob);
  if (dir_or_glob.empty()) return InvalidArgumentError("no mask directory or pattern given");
  if (fs::is_directory(given, ec)) {
    for (const auto& entry : fs::directory_iterator(given, ec)) {
      if (entry.is_regular_file(ec) && HasImageExtension(entry.path())) files.push_back(entry.path());
    }
    if (ec) return IoError("cannot list directory '" + dir_or_glob + "': " + ec.message());
    if (files.empty()) return NotFoundError("directory '" + dir_or_glob + "' holds no image files");
  } else if (IsPattern(given.filename().string())) {
    const fs::path dir = given.has_parent_path() ? given.parent_path() : fs::path(".");
    if (IsPattern(dir.string())) {
      return InvalidArgumentError("pattern '" + dir_or_glob + "': wildcards are only supported in the file name");
    }
    if (!fs::is_directory(dir, ec)) return NotFoundError("directory '" + dir.string() + "' of pattern '" + dir_or_glob + "' does not exist");
    const std::string pattern = given.filename().string();
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (!entry.is_regular_file(ec)) continue;
      if (::fnmatch(pattern.c_str(), entry.path().filename().c_str(), 0) == 0) files.push_back(entry.path());
    }
    if (ec) return IoError("cannot list directory '" + dir.string() + "': " + ec.message());
    if (files.empty()) return NotFoundError("pattern '" + dir_or_glob + "' matches no file");
  } else if (fs::is_regular_file(given, ec)) {
    files.push_back(given);
  } else {
    return NotFoundError("'" + dir_or_glob + "' is neither a directory, a pattern nor a file");
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return NaturalLess(a.filename().string(), b.filename().string());
  });
  return files;
}

namespace {

// The formats a mask comes in, by their first bytes. OpenCV would try every decoder it has
// on anything (DICOM, JPEG 2000, OpenEXR, ...), and some of those libraries abort on a corrupt
// file instead of failing (GDCM asserts: found by fuzzing): a file that is none of these is
// refused before any decoder sees it.
bool LooksLikeMaskImage(const std::string& path) {
  unsigned char b[12] = {};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return true;  // let the decoder report why it cannot be read
  const size_t n = std::fread(b, 1, sizeof b, f);
  std::fclose(f);
  auto starts = [&](const char* magic, size_t len, size_t at = 0) { return n >= at + len && std::memcmp(b + at, magic, len) == 0; };
  return starts("\x89PNG\r\n\x1a\n", 8) || starts("\xff\xd8\xff", 3) || starts("BM", 2) || starts("II*\0", 4) ||
         starts("MM\0*", 4) || (n >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') || (starts("RIFF", 4) && starts("WEBP", 4, 8));
}

}  // namespace

Status MaskSequence::Read(size_t i, cv::Mat* mask) {
  const std::string name = files_[i].string();
  if (!LooksLikeMaskImage(name)) return DataError("mask '" + name + "': not a readable image file (masks are PNG, JPEG, BMP, TIFF, PNM or WebP)");
  try {
    decoded_ = cv::imread(name, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return DataError("mask '" + name + "': cannot decode: " + e.what());
  }
  if (decoded_.empty()) return DataError("mask '" + name + "': not a readable image file");
  if (size_ == cv::Size()) size_ = decoded_.size();
  if (decoded_.size() != size_) {
    return DataError("mask '" + name + "': size " + std::to_string(decoded_.cols) + "x" +
                     std::to_string(decoded_.rows) + " differs from the sequence's " +
                     std::to_string(size_.width) + "x" + std::to_string(size_.height));
  }
  // Any colour channel non-zero counts as person (alpha is ignored); deeper images are
  // compared to zero as they are.
  cv::Mat single = decoded_;
  if (decoded_.channels() > 1) {
    cv::extractChannel(decoded_, single, 0);
    for (int c = 1; c < std::min(decoded_.channels(), 3); ++c) {
      cv::extractChannel(decoded_, planes_, c);
      cv::max(single, planes_, single);
    }
  }
  cv::compare(single, 0, *mask, cv::CMP_NE);  // CV_8UC1, 255 where non-zero
  return Status::Ok();
}

Status WriteImageAtomically(const std::filesystem::path& path, const cv::Mat& image) {
  // Encoded in memory, then written through WriteFileAtomically, which checks every write:
  // cv::imwrite reports success even when the disk is full and its file is empty.
  std::vector<uchar> bytes;
  bool ok = false;
  std::string why;
  try {
    ok = cv::imencode(path.extension().string(), image, bytes);
  } catch (const cv::Exception& e) {
    why = e.what();
  }
  if (!ok) return IoError("cannot encode image '" + path.string() + "'" + (why.empty() ? "" : ": " + why));
  return WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace geomocap::media
