// Which way a walker faces, from where the body travels (issue 21): one camera cannot tell a
// body in profile from one facing it by the silhouette alone (the capsules are round), but a
// person who walks steadily faces the way they go. The wish is given only for travel that is
// fast (faster than walk_speed over the last `window_s`) and steady: over each earlier
// `window_s` of the last `steady_window_s` the body also went that way, at least
// `steady_share` of walk_speed along the current direction. A side step or a sway goes back
// and forth (the procedural dodge's sway, 0.22 heights at 0.45 Hz, moves up to 0.6 heights a
// second, three times walk_speed) and faces across its travel, not along it: without the
// steadiness test the wish turned dodge_yaw_pitch's pelvis 62-96 degrees off (docs/ACCURACY.md,
// "Pose fit against the images"). Velocities over whole windows, not a path of frames: one
// camera's depth, from the body's growth in the image, jitters from frame to frame.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace geomocap::ik {

struct TravelHeadingOptions {
  double frame_rate_hz = 30;     // of the frames pushed
  double walk_speed = 0.2;       // heights per second (0.35 m/s at 1.75 m): slower is no walk
  double window_s = 0.5;         // the speed's window
  double steady_window_s = 1.5;  // at most this much history (a whole number of windows)
  double steady_share = 0.5;     // in [0, 1]
  double weight = 0.05;          // at twice walk_speed and above (a smooth ramp from walk_speed)
  bool IsValid() const;
};

class TravelHeading {
 public:
  explicit TravelHeading(const TravelHeadingOptions& options);
  void Reset();
  // One frame's travel (world, subject heights, Y up). Returns the facing wish's weight (0: no
  // wish this frame) and, when positive, the horizontal direction in `facing` (not unit).
  // Allocates nothing.
  double Push(const Eigen::Vector3d& travel, Eigen::Vector3d* facing);

 private:
  TravelHeadingOptions options_;
  int window_ = 1, windows_ = 1;       // frames a window, windows of history
  std::vector<Eigen::Vector2d> ring_;  // the last windows_ x window_ + 1 horizontal travels (x, z)
  long pushed_ = 0;
};

}  // namespace geomocap::ik
