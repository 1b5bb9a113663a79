// Foot contacts from the fitted foot's own motion (ik/foot_contact.h): a step's swing is no
// contact, a planted foot (with a centimetre of fitting jitter) is locked where it stands after
// the window, a lift or a pull past `release` ends the contact, and a released foot does not
// lock again before the window has filled anew.
#include "geomocap/ik/foot_contact.h"

#include <cmath>

#include <gtest/gtest.h>

namespace geomocap::ik {
namespace {

TEST(FootContact, LocksAPlantedFootAndReleasesItOnALiftOrAPull) {
  const FootContactOptions o;  // 30 fps, 5 cm, 0.75 m/s, 3 frames, 4 cm
  ASSERT_TRUE(o.IsValid());
  FootContact foot(o);
  // The swing: 10 cm a frame (3 m/s), low as it lands.
  for (int f = 0; f < 5; ++f) {
    foot.Push(Eigen::Vector3d(0.1 * f, 0.02, 0));
    EXPECT_FALSE(foot.lock()) << "swing frame " << f;
  }
  // Planted at x = 0.5, jittering by a centimetre.
  for (int f = 0; f < 10; ++f) {
    foot.Push(Eigen::Vector3d(0.5 + 0.01 * std::sin(3.0 * f), 0.01, 0.2));
    if (f < 2) {
      EXPECT_FALSE(foot.lock()) << "the last landing step is still in the window, frame " << f;
    } else {
      ASSERT_TRUE(foot.lock()) << "planted frame " << f;
      EXPECT_NEAR(foot.lock()->x(), 0.5, 0.015);
      EXPECT_EQ(foot.lock()->y(), 0);
      EXPECT_NEAR(foot.lock()->z(), 0.2, 1e-12);
    }
  }
  const Eigen::Vector3d held = *foot.lock();
  foot.Push(held + Eigen::Vector3d(0.03, 0.02, 0));  // within release and height: still held
  ASSERT_TRUE(foot.lock());
  EXPECT_EQ(*foot.lock(), held);
  foot.Push(held + Eigen::Vector3d(0, 0.07, 0));  // lifted above the contact height
  EXPECT_FALSE(foot.lock());
  // Planted again, then pulled 5 cm: released, and not locked again for the window's frames.
  for (int f = 0; f < 4; ++f) foot.Push(Eigen::Vector3d(1.0, 0.0, 0));
  ASSERT_TRUE(foot.lock());
  foot.Push(Eigen::Vector3d(1.05, 0.0, 0));
  EXPECT_FALSE(foot.lock());
  foot.Push(Eigen::Vector3d(1.05, 0.0, 0));
  foot.Push(Eigen::Vector3d(1.05, 0.0, 0));
  EXPECT_FALSE(foot.lock());
  foot.Push(Eigen::Vector3d(1.05, 0.0, 0));
  EXPECT_TRUE(foot.lock());
  foot.Reset();
  EXPECT_FALSE(foot.lock());
  FootContactOptions bad;
  bad.window_frames = 1;
  EXPECT_FALSE(bad.IsValid());
}

}  // namespace
}  // namespace geomocap::ik
