// Writing and reading videos through OpenCV's FFmpeg backend.
//
// Sequences are written as videos for viewing and for tools that want one file per view
// (docs/GROUND_TRUTH.md: video.avi). Masks must survive the round trip exactly, so the default
// codec is lossless FFV1; what Debian 12's OpenCV 4.6 + FFmpeg 5.1 writes *and reads back* was
// checked on that system: FFV1 (.avi, .mkv), HFYU and MPNG (.avi) are bit-exact; MJPG, XVID
// and mp4v are lossy (errors of about 12-14 grey levels at mask borders); .mp4 refuses FFV1 but
// takes avc1 (libx264) and mp4v, both lossy.
//
// A file is written to a temporary path beside the destination (same extension, so FFmpeg
// picks the same container) and renamed into place by Close(), so an interrupted run never
// leaves a truncated video under the final name.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"

namespace geomocap::media {

enum class VideoCodec {
  kAuto,   // by extension: .avi, .mkv: FFV1, then MJPG; .mp4: avc1, then mp4v; others: FFV1, MJPG
  kFfv1,   // lossless, .avi or .mkv
  kMjpeg,  // lossy intra-frame, widely readable
  kXvid,   // lossy MPEG-4 part 2, .avi
  kMp4v,   // lossy MPEG-4 part 2, .mp4
  kH264,   // lossy (libx264 when FFmpeg has it), .mp4 / .mkv
};

struct VideoWriterOptions {
  double fps = 30;                     // frames per second, > 0
  VideoCodec codec = VideoCodec::kAuto;  // an explicit codec has no fallback
  // kMjpeg only: JPEG quality in [0, 100], written by OpenCV's own MJPEG encoder into an .avi
  // (OpenCV 4.6's FFmpeg writer ignores VIDEOWRITER_PROP_QUALITY: on a noisy 320x240 test it
  // wrote 0.17 bit per pixel, where quality 30 of OpenCV's own gives 0.54). -1 = FFmpeg's encoder.
  int quality = -1;
};

// Writes frames (CV_8UC1 masks, converted to BGR, or CV_8UC3 BGR) of one size to a video.
class VideoWriter {
 public:
  VideoWriter();
  ~VideoWriter();  // removes the temporary file unless Close() succeeded
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Opens a temporary file beside `path` with the first codec of the fallback order that the
  // FFmpeg backend accepts. Errors name the file: the directory does not exist, no codec of the
  // order could be opened, invalid options or size.
  Status Open(const std::filesystem::path& path, cv::Size frame_size, const VideoWriterOptions& options = {});

  // Appends one frame. Errors name the file and the frame: not open, another size, another type.
  Status Write(const cv::Mat& frame);

  // Finishes the file and renames it onto the destination. Errors: not open, rename failed.
  Status Close();

  // Closes and removes the temporary file; the destination is left untouched.
  void Abandon();

  bool is_open() const;
  // The FourCC actually used ("FFV1"), empty before Open().
  const std::string& fourcc() const;
  int frames_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct VideoInfo {
  int frame_count = 0;   // frames decoded (counted by reading, not from the container header)
  cv::Size size;         // pixels
  double fps = 0;
  std::string fourcc;    // as reported by the backend
};

// Decodes the whole video to count its frames. Errors name the file: missing, unreadable.
StatusOr<VideoInfo> ProbeVideo(const std::filesystem::path& path);

// Reads up to `max_frames` frames (all when < 0) as BGR CV_8UC3 images.
Status ReadVideoFrames(const std::filesystem::path& path, std::vector<cv::Mat>* frames, int max_frames = -1);

}  // namespace geomocap::media
