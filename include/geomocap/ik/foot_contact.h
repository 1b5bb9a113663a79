// Foot contacts found from the fitted foot's own motion, and held (issue 21): a walk's tracked
// foot labels jump from frame to frame, so a foot whose label must stand still in the image
// was seldom found standing, and the fitted feet slid 8-97 cm a contact. Here a foot stands
// when its fitted sole point (the ball of the foot, under the toe) has stayed low and slow over
// the last few solved frames; it is then locked where it stands, horizontally and on the
// floor, for the fit of every later frame, until the fit, lock and all, lifts it above the
// contact height or pulls it farther than `release` from its lock: the evidence of a step.
//
// Causal, one foot per object: Lock() before a frame's solve, Push() with the solved sole point
// after it. Units are the caller's (the capture's metres); the floor is y = 0.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace geomocap::ik {

struct FootContactOptions {
  double frame_rate_hz = 30;
  double height = 0.05;     // the sole point at most this far above the floor...
  double speed = 0.75;      // ... and slower than this horizontally (units per second) ...
  int window_frames = 3;    // ... over this many solved frames starts a contact
  double release = 0.04;    // a locked sole pulled this far from its lock (horizontally) steps off
  bool IsValid() const;
};

class FootContact {
 public:
  explicit FootContact(const FootContactOptions& options);
  void Reset();
  // Where the foot is locked for the next solve (world; y the floor's 0), or none.
  const std::optional<Eigen::Vector3d>& lock() const { return lock_; }
  // The solved frame's sole point (world). Allocates nothing.
  void Push(const Eigen::Vector3d& sole);

 private:
  FootContactOptions options_;
  std::vector<Eigen::Vector3d> ring_;  // the last window_frames sole points
  long pushed_ = 0;
  std::optional<Eigen::Vector3d> lock_;
};

}  // namespace geomocap::ik
