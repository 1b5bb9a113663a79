#include "geomocap/ik/travel_heading.h"

#include <algorithm>
#include <cmath>

namespace geomocap::ik {

bool TravelHeadingOptions::IsValid() const {
  return frame_rate_hz > 0 && std::isfinite(frame_rate_hz) && walk_speed > 0 && window_s > 0 && steady_window_s >= window_s &&
         steady_window_s < 60 && steady_share >= 0 && steady_share <= 1 && weight >= 0 && std::isfinite(weight);
}

TravelHeading::TravelHeading(const TravelHeadingOptions& options) : options_(options) {
  window_ = std::max(1, static_cast<int>(std::lround(options.window_s * options.frame_rate_hz)));
  windows_ = std::max(1, static_cast<int>(std::lround(options.steady_window_s / options.window_s)));
  ring_.assign(static_cast<size_t>(windows_ * window_) + 1, Eigen::Vector2d::Zero());
}

void TravelHeading::Reset() { pushed_ = 0; }

double TravelHeading::Push(const Eigen::Vector3d& travel, Eigen::Vector3d* facing) {
  const long size = static_cast<long>(ring_.size());
  ring_[static_cast<size_t>(pushed_ % size)] = Eigen::Vector2d(travel.x(), travel.z());
  ++pushed_;
  if (pushed_ <= window_ || options_.weight <= 0) return 0;
  auto at = [&](long back) { return ring_[static_cast<size_t>((pushed_ - 1 - back) % size)]; };  // back frames ago
  const Eigen::Vector2d v = (at(0) - at(window_)) * options_.frame_rate_hz / window_;
  const double speed = v.norm();
  if (!(speed > options_.walk_speed)) return 0;
  // Steadiness over the history there is (the current window at least): every earlier window
  // went this way too.
  const Eigen::Vector2d along = v / speed;
  for (long k = 1; k < windows_ && (k + 1) * window_ < pushed_; ++k) {
    const Eigen::Vector2d earlier = (at(k * window_) - at((k + 1) * window_)) * options_.frame_rate_hz / window_;
    if (earlier.dot(along) < options_.steady_share * options_.walk_speed) return 0;
  }
  const double ramp = std::clamp((speed - options_.walk_speed) / options_.walk_speed, 0.0, 1.0);
  *facing = Eigen::Vector3d(v.x(), 0, v.y());
  return options_.weight * ramp * ramp * (3 - 2 * ramp);
}

}  // namespace geomocap::ik
