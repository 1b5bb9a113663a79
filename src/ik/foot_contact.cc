#include "geomocap/ik/foot_contact.h"

#include <algorithm>
#include <cmath>

namespace geomocap::ik {

bool FootContactOptions::IsValid() const {
  return frame_rate_hz > 0 && std::isfinite(frame_rate_hz) && height > 0 && speed > 0 && window_frames >= 2 && window_frames <= 100 &&
         release > 0 && std::isfinite(height + speed + release);
}

FootContact::FootContact(const FootContactOptions& options) : options_(options) {
  ring_.assign(static_cast<size_t>(std::max(2, options.window_frames)), Eigen::Vector3d::Zero());
}

void FootContact::Reset() {
  pushed_ = 0;
  lock_.reset();
}

void FootContact::Push(const Eigen::Vector3d& sole) {
  const long size = static_cast<long>(ring_.size());
  ring_[static_cast<size_t>(pushed_ % size)] = sole;
  ++pushed_;
  auto horizontal = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::hypot(a.x() - b.x(), a.z() - b.z()); };
  if (lock_) {
    // Held: released by a lift or a pull the lock could not hold against.
    // The window then fills again before a new contact: a foot released by a pull does not
    // lock again at once a few centimetres on, which would let it creep.
    if (sole.y() > options_.height || horizontal(sole, *lock_) > options_.release) lock_.reset(), pushed_ = 0;
    return;
  }
  if (pushed_ < size) return;
  const Eigen::Vector3d& oldest = ring_[static_cast<size_t>(pushed_ % size)];
  double highest = sole.y();
  for (const Eigen::Vector3d& p : ring_) highest = std::max(highest, p.y());
  const double speed = horizontal(sole, oldest) * options_.frame_rate_hz / static_cast<double>(size - 1);
  if (highest <= options_.height && speed <= options_.speed) lock_ = Eigen::Vector3d(sole.x(), 0, sole.z());
}

}  // namespace geomocap::ik
