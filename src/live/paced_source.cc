#include "geomocap/live/paced_source.h"

#include <thread>

namespace geomocap::live {

PacedSource::PacedSource(media::FrameSource* inner, const PacedSourceOptions& options, media::FrameSource* follower)
    : inner_(inner), follower_(follower), pace_(options) {
  info_ = inner->info();
  fps_ = options.fps > 0 ? options.fps : info_.fps > 0 ? info_.fps : 30.0;
  info_.fps = fps_;
}

StatusOr<bool> PacedSource::Next(cv::Mat* bgr, int* index) {
  // The frame a camera would hand over now is the newest one due when asked: frames whose
  // successor was due by then are stale. Judged against the time of asking, not of decoding, so
  // that a decoder slower than real time still yields a frame per call.
  const Clock::time_point asked = Clock::now();
  for (;;) {
    if (pace_.stop && pace_.stop()) {
      stopped_ = true;
      return false;
    }
    GEOMOCAP_ASSIGN_OR_RETURN(const bool more, inner_->Next(bgr, index));
    if (!more) return false;
    Clock::time_point arrival = Clock::now();
    if (pace_.pace) {
      if (!start_) {
        start_ = arrival;
        first_index_ = *index;
      }
      const auto due = [&](int k) {
        return *start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>((k - first_index_) / fps_));
      };
      const Clock::time_point mine = due(*index);
      if (arrival < mine) {
        // Sleep in short steps so that stop() is noticed within 50 ms even at 1 fps.
        while (Clock::now() < mine) {
          if (pace_.stop && pace_.stop()) {
            stopped_ = true;
            return false;
          }
          std::this_thread::sleep_until(std::min(mine, Clock::now() + std::chrono::milliseconds(50)));
        }
        arrival = mine;
      } else if (asked >= due(*index + 1)) {
        // A newer frame has arrived: this one is stale.
        ++dropped_;
        if (follower_ != nullptr) {
          int ignored = 0;
          GEOMOCAP_ASSIGN_OR_RETURN(const bool side_more, follower_->Next(&skipped_, &ignored));
          (void)side_more;  // the session notices the side's end at its next read
        }
        continue;
      } else {
        arrival = mine;
      }
    }
    arrivals_[static_cast<size_t>(returned_ % kArrivals)] = Stamp{*index, arrival};
    ++returned_;
    return true;
  }
}

std::optional<Clock::time_point> PacedSource::Arrival(int index) const {
  for (const Stamp& s : arrivals_) {
    if (s.index == index) return s.at;
  }
  return std::nullopt;
}

}  // namespace geomocap::live
