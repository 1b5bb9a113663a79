// Colour frames from a video file, an image sequence or a camera, one at a time and in order.
//
//   input "3"            camera index 3 (frames until the caller stops; count unknown)
//   a video file         OpenCV's FFmpeg backend: mp4/H.264, avi/MJPG, mkv, webm, mov; frame rate
//                        and count from the container
//   a folder or a glob   image files in natural order (media/image_sequence.h)
//
// Nothing is truncated silently: a video that decodes no frame is an error; a video whose
// decoding stops before the count its container announces ends with a warning naming the frame;
// timestamps that stray from the nominal rate (variable frame rate) give a warning. Grey images
// are returned as BGR; every frame must have the first one's size. Next() may decode into the
// buffer `bgr` already holds: clone a frame to keep it past the next call.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"

namespace geomocap::media {

struct FrameSourceOptions {
  int start = 0;        // first frame index read (earlier frames are skipped)
  int end = -1;         // one past the last frame index; -1 = to the end
  int step = 1;         // every step-th frame from start
  cv::Rect roi;         // crop every frame to this rectangle; empty = the whole frame
  // Frames decoded ahead on a thread of the source's own, overlapping decoding with the
  // caller's work; 0 = decode on the caller's thread.
  int prefetch = 0;

  bool IsValid(std::string* error) const;
};

struct FrameSourceInfo {
  std::string kind;         // "video", "images" or "camera"
  std::string name;         // the input as given
  double fps = 0;           // from the container (images: 0, unknown)
  long frame_count = -1;    // the container's count (images: the files; camera: -1)
  cv::Size size;            // after the crop
};

class FrameSource {
 public:
  // Errors name the input: nothing there, not a video nor an image sequence, no frame, a crop
  // outside the frame, invalid options.
  static StatusOr<std::unique_ptr<FrameSource>> Open(const std::string& input, const FrameSourceOptions& options = {});
  virtual ~FrameSource() = default;

  const FrameSourceInfo& info() const { return info_; }
  // The next frame (BGR CV_8UC3) and its index in the input; false at the end. Errors name the
  // frame: an image that does not decode, a size change.
  virtual StatusOr<bool> Next(cv::Mat* bgr, int* index) = 0;
  // What was noticed while reading (decoding stopped early, variable frame rate), in order.
  const std::vector<std::string>& warnings() const { return warnings_; }

 protected:
  FrameSourceInfo info_;
  FrameSourceOptions options_;
  std::vector<std::string> warnings_;
};

}  // namespace geomocap::media
