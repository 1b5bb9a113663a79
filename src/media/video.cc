#include "geomocap/media/video.h"

#include <cctype>
#include <system_error>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "geomocap/core/atomic_file.h"

namespace geomocap::media {
namespace {

std::string Quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

std::vector<const char*> CodecOrder(VideoCodec codec, const std::filesystem::path& path) {
  switch (codec) {
    case VideoCodec::kFfv1: return {"FFV1"};
    case VideoCodec::kMjpeg: return {"MJPG"};
    case VideoCodec::kXvid: return {"XVID"};
    case VideoCodec::kMp4v: return {"mp4v"};
    case VideoCodec::kH264: return {"avc1"};
    case VideoCodec::kAuto: break;
  }
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  // MP4 cannot hold FFV1; elsewhere lossless first, then the most widely readable codec.
  if (ext == ".mp4" || ext == ".m4v") return {"avc1", "mp4v"};
  return {"FFV1", "MJPG"};
}

}  // namespace

struct VideoWriter::Impl {
  cv::VideoWriter writer;
  std::filesystem::path final_path;
  std::filesystem::path temp_path;
  cv::Size size;
  std::string fourcc;
  int frames = 0;
  cv::Mat bgr;  // conversion buffer for masks, reused
};

VideoWriter::VideoWriter() : impl_(std::make_unique<Impl>()) {}

VideoWriter::~VideoWriter() { Abandon(); }

bool VideoWriter::is_open() const { return impl_->writer.isOpened(); }
const std::string& VideoWriter::fourcc() const { return impl_->fourcc; }
int VideoWriter::frames_written() const { return impl_->frames; }

Status VideoWriter::Open(const std::filesystem::path& path, cv::Size frame_size, const VideoWriterOptions& options) {
  Abandon();
  if (!(options.fps > 0)) return InvalidArgumentError("video " + Quoted(path) + ": fps must be > 0");
  if (frame_size.width <= 0 || frame_size.height <= 0) {
    return InvalidArgumentError("video " + Quoted(path) + ": empty frame size");
  }
  std::error_code ec;
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir, ec)) {
    return NotFoundError("video " + Quoted(path) + ": directory " + Quoted(dir) + " does not exist");
  }
  Impl& s = *impl_;
  s.final_path = path;
  s.temp_path = TemporaryPathFor(path);
  s.size = frame_size;
  s.frames = 0;
  std::string tried;
  if (options.quality >= 0) {
    std::string ext = path.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (options.codec != VideoCodec::kMjpeg || options.quality > 100 || ext != ".avi") {
      s.temp_path.clear();
      return InvalidArgumentError("video " + Quoted(path) + ": a quality (0-100) is for MJPG into an .avi only");
    }
    try {
      if (s.writer.open(s.temp_path.string(), cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), options.fps,
                        frame_size, true) &&
          s.writer.set(cv::VIDEOWRITER_PROP_QUALITY, options.quality)) {
        s.fourcc = "MJPG";
        return Status::Ok();
      }
    } catch (const cv::Exception&) {
      // Reported below like any codec that would not open.
    }
    s.writer.release();
    std::filesystem::remove(s.temp_path, ec);
    s.temp_path.clear();
    return UnsupportedError("video " + Quoted(path) + ": OpenCV's MJPEG writer could not open it");
  }
  for (const char* code : CodecOrder(options.codec, path)) {
    const int fourcc = cv::VideoWriter::fourcc(code[0], code[1], code[2], code[3]);
    try {
      if (s.writer.open(s.temp_path.string(), cv::CAP_FFMPEG, fourcc, options.fps, frame_size, true)) {
        s.fourcc = code;
        return Status::Ok();
      }
    } catch (const cv::Exception&) {
      // Treated as "this codec is not available"; the next one is tried.
    }
    s.writer.release();
    std::filesystem::remove(s.temp_path, ec);
    tried += tried.empty() ? code : std::string(", ") + code;
  }
  s.temp_path.clear();
  return UnsupportedError("video " + Quoted(path) + ": FFmpeg could not open a writer with any of " + tried);
}

Status VideoWriter::Write(const cv::Mat& frame) {
  Impl& s = *impl_;
  if (!s.writer.isOpened()) return InvalidArgumentError("video: Write() before Open()");
  const std::string where = "video " + Quoted(s.final_path) + ", frame " + std::to_string(s.frames);
  if (frame.size() != s.size) return InvalidArgumentError(where + ": size differs from the one given to Open()");
  try {
    if (frame.type() == CV_8UC1) {
      cv::cvtColor(frame, s.bgr, cv::COLOR_GRAY2BGR);
      s.writer.write(s.bgr);
    } else if (frame.type() == CV_8UC3) {
      s.writer.write(frame);
    } else {
      return InvalidArgumentError(where + ": frames must be CV_8UC1 or CV_8UC3");
    }
  } catch (const cv::Exception& e) {
    return IoError(where + ": " + e.what());
  }
  ++s.frames;
  return Status::Ok();
}

Status VideoWriter::Close() {
  Impl& s = *impl_;
  if (!s.writer.isOpened()) return InvalidArgumentError("video: Close() without an open file");
  try {
    s.writer.release();
  } catch (const cv::Exception& e) {
    const Status failed = IoError("video " + Quoted(s.final_path) + ": finishing failed: " + e.what());
    Abandon();
    return failed;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(s.temp_path, ec)) {
    s.temp_path.clear();
    return IoError("video " + Quoted(s.final_path) + ": the encoder wrote no file");
  }
  const std::filesystem::path temp = s.temp_path;
  s.temp_path.clear();
  return CommitTemporary(temp, s.final_path);
}

void VideoWriter::Abandon() {
  Impl& s = *impl_;
  try {
    s.writer.release();
  } catch (const cv::Exception&) {
    // Nothing to report: the file is being discarded.
  }
  if (!s.temp_path.empty()) {
    std::error_code ec;
    std::filesystem::remove(s.temp_path, ec);
    s.temp_path.clear();
  }
}

StatusOr<VideoInfo> ProbeVideo(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFoundError("video " + Quoted(path) + " does not exist");
  try {
    cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
    if (!capture.isOpened()) return DataError("video " + Quoted(path) + ": FFmpeg cannot open it");
    VideoInfo info;
    info.fps = capture.get(cv::CAP_PROP_FPS);
    const int code = static_cast<int>(capture.get(cv::CAP_PROP_FOURCC));
    for (int k = 0; k < 4; ++k) info.fourcc += static_cast<char>((code >> (8 * k)) & 0xff);
    cv::Mat frame;
    while (capture.read(frame)) {
      if (info.frame_count == 0) info.size = frame.size();
      ++info.frame_count;
    }
    return info;
  } catch (const cv::Exception& e) {
    return DataError("video " + Quoted(path) + ": " + e.what());
  }
}

Status ReadVideoFrames(const std::filesystem::path& path, std::vector<cv::Mat>* frames, int max_frames) {
  if (frames == nullptr) return InvalidArgumentError("video: no frame list given");
  frames->clear();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFoundError("video " + Quoted(path) + " does not exist");
  try {
    cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
    if (!capture.isOpened()) return DataError("video " + Quoted(path) + ": FFmpeg cannot open it");
    cv::Mat frame;
    while ((max_frames < 0 || static_cast<int>(frames->size()) < max_frames) && capture.read(frame)) {
      frames->push_back(frame.clone());
    }
    return Status::Ok();
  } catch (const cv::Exception& e) {
    return DataError("video " + Quoted(path) + ": " + e.what());
  }
}

}  // namespace geomocap::media
