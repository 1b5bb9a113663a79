// Clip smoothing: quaternion filtering keeps the motion, removes the jitter, keeps no lag
// (Butterworth) or stays causal (One Euro), and never turns a sign flip into a spin.
#include "geomocap/rig/smoothing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rig_test_util.h"

namespace geomocap::rig {
namespace {

using test::AngleBetween;

Skeleton TwoJoints() {
  Skeleton s;
  s.joints.push_back({"root", -1, Eigen::Vector3d::Zero(), RotationOrder::kZXY, std::nullopt});
  s.joints.push_back({"arm", 0, Eigen::Vector3d(0, 1, 0), RotationOrder::kZXY, Eigen::Vector3d(0, 1, 0)});
  return s;
}

// The arm swings about Z by 40 degrees at `hz`, plus Gaussian noise of `noise_deg` about a
// random axis each frame; the root travels along X with the same noise in metres / 100.
struct Swing {
  Clip clip, truth;
};

Swing MakeSwing(int frames, double hz, double noise_deg, unsigned seed = 7) {
  Swing s;
  s.clip.skeleton = s.truth.skeleton = TwoJoints();
  s.clip.frame_time_s = s.truth.frame_time_s = 1.0 / 30;
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    const double angle = 40 * std::numbers::pi / 180 * std::sin(2 * std::numbers::pi * hz * t);
    Pose truth;
    truth.root_translation = Eigen::Vector3d(0.5 * t, 1, 0);
    truth.local_rotations = {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()))};
    Pose noisy = truth;
    const Eigen::Vector3d axis = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    noisy.local_rotations[1] = Eigen::Quaterniond(Eigen::AngleAxisd(noise_deg * std::numbers::pi / 180 * gauss(rng), axis)) *
                               truth.local_rotations[1];
    noisy.root_translation += Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) * noise_deg / 100;
    s.truth.poses.push_back(truth);
    s.clip.poses.push_back(noisy);
  }
  return s;
}

double MeanErrorDeg(const Clip& a, const Clip& b, int joint) {
  double sum = 0;
  for (int f = 0; f < a.num_frames(); ++f) {
    sum += AngleBetween(a.poses[static_cast<size_t>(f)].local_rotations[static_cast<size_t>(joint)],
                        b.poses[static_cast<size_t>(f)].local_rotations[static_cast<size_t>(joint)]);
  }
  return sum / a.num_frames() * 180 / std::numbers::pi;
}

TEST(Butterworth, RemovesJitterKeepsTheMotion) {
  Swing s = MakeSwing(300, 0.5, 3.0);
  const double raw_error = MeanErrorDeg(s.clip, s.truth, 1);
  const double raw_jitter = RotationJitterDeg(s.clip);
  ASSERT_TRUE(SmoothClipButterworth({.cutoff_hz = 3.0}, &s.clip).ok());
  // White noise keeps about sqrt(cut-off / Nyquist) = 0.45 of its amplitude below 3 Hz of 15.
  EXPECT_LT(MeanErrorDeg(s.clip, s.truth, 1), 0.55 * raw_error);
  EXPECT_LT(RotationJitterDeg(s.clip), 0.1 * raw_jitter);
  EXPECT_TRUE(s.clip.Validate().ok());
}

TEST(Butterworth, HasNoLag) {
  // A clean swing well below the cut-off comes back where it was, frame for frame: a
  // one-way filter would delay it by several frames (degrees of error at the zero crossings).
  Swing s = MakeSwing(240, 0.5, 0.0);
  ASSERT_TRUE(SmoothClipButterworth({.cutoff_hz = 6.0}, &s.clip).ok());
  EXPECT_LT(MeanErrorDeg(s.clip, s.truth, 1), 0.05);
  // The ends too: point reflection continues the root's ramp instead of pulling it to zero.
  EXPECT_NEAR(s.clip.poses.front().root_translation.x(), 0.0, 1e-3);
  EXPECT_NEAR(s.clip.poses.back().root_translation.x(), s.truth.poses.back().root_translation.x(), 1e-3);
}

TEST(Butterworth, SignFlipsAreNotTurns) {
  // q and -q alternate frame by frame: the same rotation, so nothing may move.
  Swing s = MakeSwing(60, 0.0, 0.0);
  for (int f = 1; f < 60; f += 2) s.clip.poses[static_cast<size_t>(f)].local_rotations[1].coeffs() *= -1;
  ASSERT_TRUE(SmoothClipButterworth({}, &s.clip).ok());
  EXPECT_LT(MeanErrorDeg(s.clip, s.truth, 1), 1e-6);
}

TEST(Butterworth, RejectsACutoffAboveNyquist) {
  Swing s = MakeSwing(30, 0.5, 0.0);
  const Status status = SmoothClipButterworth({.cutoff_hz = 15.0}, &s.clip);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("half the frame rate"), std::string::npos) << status.message();
}

TEST(OneEuro, IsCausalAndSmoothsStillPoses) {
  // A still arm with jitter, then a step of 60 degrees at frame 100: before the step the
  // output cannot know of it; after it, the arm gets there within a few frames.
  Swing s = MakeSwing(200, 0.0, 2.0);
  for (int f = 100; f < 200; ++f) {
    s.clip.poses[static_cast<size_t>(f)].local_rotations[1] =
        Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 3, Eigen::Vector3d::UnitZ())) * s.clip.poses[static_cast<size_t>(f)].local_rotations[1];
  }
  Clip before = s.clip;
  before.poses.resize(100);
  Clip smoothed_before = before;
  ASSERT_TRUE(SmoothClipOneEuro({}, &smoothed_before).ok());
  ASSERT_TRUE(SmoothClipOneEuro({}, &s.clip).ok());
  for (int f = 0; f < 100; ++f) {
    EXPECT_LT(AngleBetween(s.clip.poses[static_cast<size_t>(f)].local_rotations[1], smoothed_before.poses[static_cast<size_t>(f)].local_rotations[1]),
              1e-12)
        << "frame " << f << " saw the future";
  }
  EXPECT_LT(RotationJitterDeg(smoothed_before), 0.5 * RotationJitterDeg(before));
  const Eigen::Quaterniond target(Eigen::AngleAxisd(std::numbers::pi / 3, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(AngleBetween(s.clip.poses[130].local_rotations[1], target) * 180 / std::numbers::pi, 5.0);
}

TEST(Smoothing, ShortClipsAreLeftAlone) {
  Swing s = MakeSwing(2, 0.5, 5.0);
  const Clip copy = s.clip;
  ASSERT_TRUE(SmoothClipButterworth({}, &s.clip).ok());
  ASSERT_TRUE(SmoothClipOneEuro({}, &s.clip).ok());
  EXPECT_LT(MeanErrorDeg(s.clip, copy, 1), 1e-12);
}

}  // namespace
}  // namespace geomocap::rig
