#include "geomocap/media/frame_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "geomocap/media/image_sequence.h"

namespace geomocap::media {
namespace {

namespace fs = std::filesystem;

bool IsVideoExtension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == ".mp4" || e == ".avi" || e == ".mkv" || e == ".webm" || e == ".mov" || e == ".m4v" || e == ".mpg" ||
         e == ".mpeg" || e == ".wmv" || e == ".flv";
}

bool AllDigits(const std::string& s) {
  return !s.empty() && s.size() <= 3 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// Crops, converts grey to BGR and checks the size against the first frame.
Status Finish(const cv::Mat& decoded, const FrameSourceOptions& o, const std::string& where, cv::Size* size, cv::Mat* out) {
  cv::Mat bgr;
  if (decoded.channels() == 1) {
    cv::cvtColor(decoded, bgr, cv::COLOR_GRAY2BGR);
  } else if (decoded.channels() == 4) {
    cv::cvtColor(decoded, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = decoded;
  }
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U, bgr.depth() == CV_16U ? 1.0 / 257 : 1.0);
  if (!o.roi.empty()) {
    if ((o.roi & cv::Rect(0, 0, bgr.cols, bgr.rows)) != o.roi) {
      return InvalidArgumentError(where + ": the crop " + std::to_string(o.roi.x) + "," + std::to_string(o.roi.y) + "," +
                                  std::to_string(o.roi.width) + "," + std::to_string(o.roi.height) + " is outside the " +
                                  std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " frame");
    }
    bgr = bgr(o.roi);
  }
  if (size->area() == 0) *size = bgr.size();
  if (bgr.size() != *size) {
    return DataError(where + ": size " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " differs from the first frame's " +
                     std::to_string(size->width) + "x" + std::to_string(size->height));
  }
  bgr.copyTo(*out);
  return Status::Ok();
}

class VideoSource : public FrameSource {
 public:
  Status Init(const std::string& input, const FrameSourceOptions& o, bool camera) {
    options_ = o;
    info_.name = input;
    info_.kind = camera ? "camera" : "video";
    if (camera) {
      // Video4Linux directly: letting OpenCV try every backend probes GStreamer and USB
      // libraries that leak on failure (LeakSanitizer saw libusb's device list).
      capture_.open(std::stoi(input), cv::CAP_V4L2);
    } else {
      capture_.open(input, cv::CAP_FFMPEG);
    }
    if (!capture_.isOpened()) {
      return camera ? NotFoundError("camera " + input + ": cannot be opened (no such device?)")
                    : DataError("video '" + input + "': cannot be opened (not a video, or its codec is missing)");
    }
    info_.fps = capture_.get(cv::CAP_PROP_FPS);
    info_.frame_count = camera ? -1 : static_cast<long>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
    // Read the first frame now: a file that opens but decodes nothing is an error here.
    cv::Mat first;
    if (!capture_.read(first) || first.empty()) {
      return DataError(camera ? "camera " + input + ": no frame" : "video '" + input + "': no frame could be decoded");
    }
    pending_ = first;
    next_ = 0;
    GEOMOCAP_RETURN_IF_ERROR(Finish(first, options_, Where(0), &info_.size, &scratch_));
    return Status::Ok();
  }

  StatusOr<bool> Next(cv::Mat* bgr, int* index) override {
    for (;;) {
      if (options_.end >= 0 && next_ >= options_.end) return false;
      cv::Mat frame;
      if (!pending_.empty()) {
        frame = pending_;
        pending_.release();
      } else if (!capture_.read(frame) || frame.empty()) {
        if (info_.kind == "video" && info_.frame_count > 0 && next_ < info_.frame_count - 1) {
          warnings_.push_back("video '" + info_.name + "': decoding stopped at frame " + std::to_string(next_) + " of the " +
                              std::to_string(info_.frame_count) + " its container announces");
        }
        return false;
      }
      const int i = next_++;
      CheckTimestamp(i);
      if (i < options_.start || (i - options_.start) % options_.step != 0) continue;
      GEOMOCAP_RETURN_IF_ERROR(Finish(frame, options_, Where(i), &info_.size, bgr));
      *index = i;
      return true;
    }
  }

 private:
  std::string Where(int i) const {
    return (info_.kind == "camera" ? "camera " + info_.name : "video '" + info_.name + "'") + " frame " + std::to_string(i);
  }
  // Variable frame rate: the decoder's timestamp strays from index / fps by more than half a frame.
  void CheckTimestamp(int i) {
    if (info_.kind != "video" || warned_vfr_ || !(info_.fps > 0) || i < 1) return;
    const double ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    if (!(ms > 0)) return;
    const double expected = 1000.0 * i / info_.fps;
    if (std::abs(ms - expected) > 500.0 / info_.fps && std::abs(ms - expected - 1000.0 / info_.fps) > 500.0 / info_.fps) {
      warned_vfr_ = true;
      warnings_.push_back("video '" + info_.name + "': frame " + std::to_string(i) + " is at " + std::to_string(ms) + " ms, not " +
                          std::to_string(expected) + " ms: the frame rate looks variable; frames are taken in order, at the nominal " +
                          std::to_string(info_.fps) + " fps");
    }
  }

  cv::VideoCapture capture_;
  cv::Mat pending_, scratch_;
  int next_ = 0;
  bool warned_vfr_ = false;
};

class ImageSource : public FrameSource {
 public:
  Status Init(const std::string& input, const FrameSourceOptions& o) {
    options_ = o;
    info_.name = input;
    info_.kind = "images";
    GEOMOCAP_ASSIGN_OR_RETURN(files_, ListImageFiles(input));
    info_.frame_count = static_cast<long>(files_.size());
    cv::Mat first;
    GEOMOCAP_RETURN_IF_ERROR(Decode(0, &first));
    return Status::Ok();
  }

  StatusOr<bool> Next(cv::Mat* bgr, int* index) override {
    if (next_ < options_.start) next_ = options_.start;
    const int last = options_.end >= 0 ? std::min<int>(options_.end, static_cast<int>(files_.size())) : static_cast<int>(files_.size());
    if (next_ >= last) return false;
    const int i = next_;
    next_ += options_.step;
    GEOMOCAP_RETURN_IF_ERROR(Decode(static_cast<size_t>(i), bgr));
    *index = i;
    return true;
  }

 private:
  Status Decode(size_t i, cv::Mat* out) {
    const std::string path = files_[i].string();
    const cv::Mat decoded = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (decoded.empty()) return DataError("'" + path + "': not a readable image file");
    return Finish(decoded, options_, "'" + path + "'", &info_.size, out);
  }

  std::vector<fs::path> files_;
  int next_ = 0;
};

}  // namespace

bool FrameSourceOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (start < 0) return fail("start must be >= 0");
  if (end >= 0 && end <= start) return fail("end must be after start");
  if (step < 1) return fail("step must be >= 1");
  if (!roi.empty() && (roi.x < 0 || roi.y < 0)) return fail("the crop must start inside the frame");
  return true;
}

StatusOr<std::unique_ptr<FrameSource>> FrameSource::Open(const std::string& input, const FrameSourceOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError("input '" + input + "': " + why);
  if (AllDigits(input) && !fs::exists(input)) {
    auto source = std::make_unique<VideoSource>();
    GEOMOCAP_RETURN_IF_ERROR(source->Init(input, options, /*camera=*/true));
    return std::unique_ptr<FrameSource>(std::move(source));
  }
  const fs::path path(input);
  std::error_code ec;
  if (fs::is_regular_file(path, ec) && IsVideoExtension(path)) {
    auto source = std::make_unique<VideoSource>();
    GEOMOCAP_RETURN_IF_ERROR(source->Init(input, options, /*camera=*/false));
    return std::unique_ptr<FrameSource>(std::move(source));
  }
  if (!fs::exists(path, ec) && input.find_first_of("*?[") == std::string::npos) {
    return NotFoundError("input '" + input + "': no such file or folder");
  }
  auto source = std::make_unique<ImageSource>();
  GEOMOCAP_RETURN_IF_ERROR(source->Init(input, options));
  return std::unique_ptr<FrameSource>(std::move(source));
}

}  // namespace geomocap::media
