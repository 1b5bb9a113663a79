#include "geomocap/media/frame_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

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

// In place: converts grey / BGRA / 16-bit to BGR 8-bit, crops, and checks the size against the
// first frame. A decoded BGR frame without a crop passes untouched (no copy).
Status Finish(const FrameSourceOptions& o, const std::string& where, cv::Size* size, cv::Mat* frame, cv::Mat* scratch) {
  if (frame->channels() == 1 || frame->channels() == 4) {
    cv::cvtColor(*frame, *scratch, frame->channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR);
    std::swap(*frame, *scratch);
  }
  if (frame->depth() != CV_8U) {
    frame->convertTo(*scratch, CV_8U, frame->depth() == CV_16U ? 1.0 / 257 : 1.0);
    std::swap(*frame, *scratch);
  }
  if (!o.roi.empty()) {
    if ((o.roi & cv::Rect(0, 0, frame->cols, frame->rows)) != o.roi) {
      return InvalidArgumentError(where + ": the crop " + std::to_string(o.roi.x) + "," + std::to_string(o.roi.y) + "," +
                                  std::to_string(o.roi.width) + "," + std::to_string(o.roi.height) + " is outside the " +
                                  std::to_string(frame->cols) + "x" + std::to_string(frame->rows) + " frame");
    }
    (*frame)(o.roi).copyTo(*scratch);
    std::swap(*frame, *scratch);
  }
  if (size->area() == 0) *size = frame->size();
  if (frame->size() != *size) {
    return DataError(where + ": size " + std::to_string(frame->cols) + "x" + std::to_string(frame->rows) +
                     " differs from the first frame's " + std::to_string(size->width) + "x" + std::to_string(size->height));
  }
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
    if (!capture_.read(pending_) || pending_.empty()) {
      return DataError(camera ? "camera " + input + ": no frame" : "video '" + input + "': no frame could be decoded");
    }
    next_ = 0;
    cv::Mat first = pending_.clone();
    GEOMOCAP_RETURN_IF_ERROR(Finish(options_, Where(0), &info_.size, &first, &scratch_));
    return Status::Ok();
  }

  StatusOr<bool> Next(cv::Mat* bgr, int* index) override {
    for (;;) {
      if (options_.end >= 0 && next_ >= options_.end) return false;
      // Decoded straight into the caller's buffer: no allocation or copy per frame.
      if (!pending_.empty()) {
        std::swap(*bgr, pending_);
        pending_.release();
      } else if (ended_ || !capture_.read(*bgr) || bgr->empty()) {
        if (!ended_ && info_.kind == "video" && info_.frame_count > 0 && next_ < info_.frame_count - 1) {
          // With a variable rate the container's count is its duration times the nominal rate.
          warnings_.push_back("video '" + info_.name + "': decoding stopped at frame " + std::to_string(next_) + " of the " +
                              std::to_string(info_.frame_count) + " its container announces" +
                              (warned_vfr_ ? " (an estimate from its duration at the nominal rate, which a variable frame "
                                             "rate makes unreliable)"
                                           : ""));
        }
        ended_ = true;
        return false;
      }
      const int i = next_++;
      CheckTimestamp(i);
      if (i < options_.start || (i - options_.start) % options_.step != 0) continue;
      GEOMOCAP_RETURN_IF_ERROR(Finish(options_, Where(i), &info_.size, bgr, &scratch_));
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
  bool ended_ = false;  // the end is reported (and warned about) once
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
    *out = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (out->empty()) return DataError("'" + path + "': not a readable image file");
    return Finish(options_, "'" + path + "'", &info_.size, out, &scratch_);
  }

  std::vector<fs::path> files_;
  cv::Mat scratch_;
  int next_ = 0;
};

// Decodes on a thread of its own, up to `depth` frames ahead of the caller, so that decoding
// and the caller's work on the previous frame overlap: on two cores `video -> masks` costs the
// slower of the two instead of their sum. Frame buffers circulate between the two threads
// (swapped, never copied), so nothing is allocated per frame once warm; a buffer the caller
// still shares is not reused.
class PrefetchSource : public FrameSource {
 public:
  PrefetchSource(std::unique_ptr<FrameSource> inner, int depth) : inner_(std::move(inner)), ring_(static_cast<size_t>(depth)) {
    info_ = inner_->info();
    options_ = FrameSourceOptions{};
    thread_ = std::thread([this] { Produce(); });
  }
  ~PrefetchSource() override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }

  StatusOr<bool> Next(cv::Mat* bgr, int* index) override {
    std::unique_lock<std::mutex> lock(mu_);
    changed_.wait(lock, [&] { return count_ > 0; });
    Slot& slot = ring_[head_];
    for (std::string& w : slot.warnings) warnings_.push_back(std::move(w));
    slot.warnings.clear();
    if (slot.size.area() > 0) info_.size = slot.size;
    StatusOr<bool> result = slot.result;
    if (result.ok() && *result) {
      // The caller's previous buffer goes back into the ring for a later frame, unless the
      // caller kept a reference to it.
      if (bgr->u != nullptr && bgr->u->refcount > 1) bgr->release();
      std::swap(*bgr, slot.frame);
      *index = slot.index;
    }
    if (!result.ok() || *result) {
      head_ = (head_ + 1) % ring_.size();
      --count_;
      lock.unlock();
      changed_.notify_all();
    }
    // The end (or an error) stays in its slot: every later call returns it again.
    return result;
  }

 private:
  struct Slot {
    cv::Mat frame;
    int index = -1;
    StatusOr<bool> result = false;
    std::vector<std::string> warnings;
    cv::Size size;
  };

  void Produce() {
    cv::Mat work;
    size_t warnings_seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mu_);
        changed_.wait(lock, [&] { return stop_ || count_ < ring_.size(); });
        if (stop_) return;
      }
      int index = -1;
      StatusOr<bool> result = false;
      try {
        result = inner_->Next(&work, &index);
      } catch (const cv::Exception& e) {
        result = DataError("input '" + info_.name + "': decoding failed: " + e.what());
      }
      std::lock_guard<std::mutex> lock(mu_);
      Slot& slot = ring_[(head_ + count_) % ring_.size()];
      std::swap(slot.frame, work);
      slot.index = index;
      slot.result = result;
      slot.size = inner_->info().size;
      const std::vector<std::string>& w = inner_->warnings();
      for (; warnings_seen < w.size(); ++warnings_seen) slot.warnings.push_back(w[warnings_seen]);
      ++count_;
      changed_.notify_all();
      if (!result.ok() || !*result) return;  // the end: nothing more to decode
    }
  }

  std::unique_ptr<FrameSource> inner_;
  std::vector<Slot> ring_;
  size_t head_ = 0, count_ = 0;  // guarded by mu_
  bool stop_ = false;
  std::mutex mu_;
  std::condition_variable changed_;
  std::thread thread_;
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
  if (prefetch < 0 || prefetch > 64) return fail("prefetch must be in [0, 64] frames");
  return true;
}

namespace {
StatusOr<std::unique_ptr<FrameSource>> OpenDirect(const std::string& input, const FrameSourceOptions& options) {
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

}  // namespace

StatusOr<std::unique_ptr<FrameSource>> FrameSource::Open(const std::string& input, const FrameSourceOptions& options) {
  GEOMOCAP_ASSIGN_OR_RETURN(std::unique_ptr<FrameSource> source, OpenDirect(input, options));
  if (options.prefetch == 0) return source;
  return std::unique_ptr<FrameSource>(std::make_unique<PrefetchSource>(std::move(source), options.prefetch));
}

}  // namespace geomocap::media
