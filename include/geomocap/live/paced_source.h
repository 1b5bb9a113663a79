// A frame source that behaves like a camera: a video file's frames are released at the video's
// own rate (frame k at start + k / fps, wall clock), so that `geomocap live` on a file is the
// same real-time session as on a camera, and testable without one.
//
// When the work downstream falls behind, a frame whose successor was already due when Next was
// called is stale: it is skipped (counted in dropped(), as a camera's driver overwrites an
// unread buffer) and the next one is returned. (Judged at the call, not after decoding: a
// video that decodes slower than its rate still gives a frame per call, each one late.) The chain itself never waits for a later frame. Each frame's arrival time
// (when it was due, or when a camera handed it over) is kept for the last kArrivals frames, so
// that a sink can measure the latency from a frame's arrival to its pose.
//
// A second view (`follower`) is read in step: a front frame skipped skips the follower's frame
// too, so that the views stay paired. stop() (polled before every frame) ends the input as if
// the video had ended: the capture then finishes with what it saw (a recording is committed).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <optional>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"
#include "geomocap/media/frame_source.h"

namespace geomocap::live {

using Clock = std::chrono::steady_clock;

struct PacedSourceOptions {
  // true: release frame k at the first frame's arrival + k / fps (a video file). false: a camera,
  // which paces itself; frames arrive when Next returns them.
  bool pace = true;
  double fps = 0;  // Hz; 0: the inner source's, else 30
  // Polled before every frame; true ends the input (Next returns false). Null: never.
  std::function<bool()> stop;
};

class PacedSource : public media::FrameSource {
 public:
  static constexpr int kArrivals = 256;  // arrival times kept (frames)

  // `inner` and `follower` (null: none) not owned; they must outlive this source.
  PacedSource(media::FrameSource* inner, const PacedSourceOptions& options, media::FrameSource* follower = nullptr);

  StatusOr<bool> Next(cv::Mat* bgr, int* index) override;

  // When frame `index` arrived; empty when it was not returned or is older than kArrivals frames.
  std::optional<Clock::time_point> Arrival(int index) const;
  long dropped() const { return dropped_.load(); }  // frames skipped as stale
  long returned() const { return returned_; }       // frames handed out
  bool stopped() const { return stopped_; }         // stop() ended the input
  double fps() const { return fps_; }

 private:
  media::FrameSource* inner_;
  media::FrameSource* follower_;
  PacedSourceOptions pace_;
  double fps_;
  std::optional<Clock::time_point> start_;  // the first frame's arrival
  int first_index_ = 0;
  long returned_ = 0;
  std::atomic<long> dropped_{0};
  bool stopped_ = false;
  struct Stamp {
    int index = -1;
    Clock::time_point at;
  };
  std::array<Stamp, kArrivals> arrivals_{};
  cv::Mat skipped_;  // the follower's skipped frames decode here
};

}  // namespace geomocap::live
