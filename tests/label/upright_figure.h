// What the label tests share: the labels' indices in the standing profile, and the silhouette
// measures of an upright figure 200 px tall (top at y = 20, floor at y = 219, CoG at (160, 120)).
#pragma once

#include <numbers>

#include "geomocap/label/bayes.h"

namespace geomocap::label::testing {

inline constexpr int kHead = 0, kLeftHand = 1, kRightHand = 2, kLeftFoot = 3, kRightFoot = 4;

inline SilhouetteMeasures Upright() {
  SilhouetteMeasures m;
  m.centre_of_gravity = {160, 120};
  m.height = 200;
  m.head_limit_y = 20;
  m.bottom_y = 219;
  m.torso_valid = true;
  m.torso_angle = std::numbers::pi_v<float> / 2;
  return m;
}

}  // namespace geomocap::label::testing
