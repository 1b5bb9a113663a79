// The facing wish from the travel (ik/travel_heading.h): a steady walk gives it along the
// travel, once the speed's window is full; a sway as fast as a walk (the procedural dodge's)
// gives none after its first turns (until the history holds a turn, a swing looks like the
// start of a walk), a slow drift none at all.
#include "geomocap/ik/travel_heading.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace geomocap::ik {
namespace {

constexpr double kFps = 30;

TEST(TravelHeading, ASteadyWalkFacesItsTravel) {
  TravelHeading heading(TravelHeadingOptions{});
  int wishes = 0;
  for (int f = 0; f < 90; ++f) {
    const double t = f / kFps;
    // 0.6 heights a second toward +X and a little toward the camera, with a bob and 1 % jitter.
    const Eigen::Vector3d travel(0.6 * t + 0.01 * std::sin(7.0 * f), 0.01 * std::sin(2 * std::numbers::pi * 2 * t), 0.1 * t);
    Eigen::Vector3d facing;
    const double w = heading.Push(travel, &facing);
    if (f < 15) {
      EXPECT_EQ(w, 0) << "frame " << f << ": the speed's window is not full";
      continue;
    }
    ASSERT_GT(w, 0) << "frame " << f;
    ++wishes;
    EXPECT_NEAR(w, TravelHeadingOptions{}.weight, 1e-12) << "twice walk_speed and above: the full weight";
    EXPECT_NEAR(std::atan2(facing.z(), facing.x()), std::atan2(0.1, 0.6), 0.05) << "frame " << f;
  }
  EXPECT_EQ(wishes, 90 - 15);
}

TEST(TravelHeading, ASwayOrASlowDriftGivesNone) {
  TravelHeading sway(TravelHeadingOptions{}), slow(TravelHeadingOptions{});
  int sway_wishes = 0;
  for (int f = 0; f < 150; ++f) {
    const double t = f / kFps;
    Eigen::Vector3d facing;
    // The dodge's sway: 0.22 heights at 0.45 Hz, up to 0.62 heights a second.
    if (sway.Push(Eigen::Vector3d(0.22 * std::sin(2 * std::numbers::pi * 0.45 * t), 0, 0), &facing) > 0 && f >= 60) ++sway_wishes;
    EXPECT_EQ(slow.Push(Eigen::Vector3d(0.15 * t, 0, 0), &facing), 0) << "frame " << f << ": slower than walk_speed";
  }
  EXPECT_EQ(sway_wishes, 0);
  // After a reset the history is gone: no wish until the window fills again.
  sway.Reset();
  Eigen::Vector3d facing;
  EXPECT_EQ(sway.Push(Eigen::Vector3d(5, 0, 0), &facing), 0);
  TravelHeadingOptions bad;
  bad.steady_window_s = 0.1;  // shorter than the speed's window
  EXPECT_FALSE(bad.IsValid());
}

}  // namespace
}  // namespace geomocap::ik
