// Planar two-link inverse kinematics (thesis 4.2.1, Fig. 4.6, eq. 4.2-4.6): the shoulder-elbow-
// wrist or hip-knee-ankle chain of one limb in the image plane, from its anchor to a crucial point.
//
//   B^2    = Xp^2 + Yp^2                           (4.2)  anchor-to-target distance
//   alpha  = atan2(Yp, Xp)                         (4.3)  direction of the anchor-to-target line
//   beta   = acos((l1^2 - l2^2 + B^2) / (2 l1 B))  (4.4)  angle between that line and link 1
//   theta1 = alpha + beta                          (4.5)  direction of link 1
//   theta2 = acos((l1^2 + l2^2 - B^2) / (2 l1 l2)) (4.6)  interior angle at the middle joint
//
// Angles here are radians, counter-clockwise, in the plane's own axes (x right, y up; image
// code flips y first). For every reachable target there are two solutions, mirror images about
// the anchor-target line: theta1 = alpha + beta with the middle joint on one side, alpha - beta
// on the other. Human joints rule one of them out most of the time (thesis 4.2.2, Table 4.1):
// the solver keeps the solution within the chain's limits, then the one nearest the previous
// frame's, and never returns a pose outside the limits.
#pragma once

#include <numbers>
#include <optional>

#include <Eigen/Core>

namespace geomocap::ik {

// One limb's chain and its joint ranges, radians. `link1` is measured from the reference
// direction (the parent bone: the torso axis for an arm, the pelvis axis for a leg), `bend` is
// link 2's direction relative to link 1 (0 = straight, positive = counter-clockwise). Ranges may
// be one-sided: an elbow only bends one way, [0, 150 deg] for one arm and [-150, 0] for the
// mirrored one.
struct TwoLinkChain {
  double l1 = 1;  // > 0, plane units (pixels, metres)
  double l2 = 1;  // > 0
  double link1_min = -std::numbers::pi, link1_max = std::numbers::pi;
  double bend_min = -std::numbers::pi, bend_max = std::numbers::pi;

  bool IsValid() const;  // positive finite lengths, min <= max within [-pi, pi]
};

struct TwoLinkPose {
  double link1 = 0;  // radians, relative to the reference direction, in [-pi, pi]
  double bend = 0;   // radians, relative to link 1, in [-pi, pi]
};

struct TwoLinkResult {
  TwoLinkPose pose;
  Eigen::Vector2d middle = Eigen::Vector2d::Zero();  // the middle joint (elbow, knee)
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();     // the end of link 2 (wrist, ankle)
  bool reachable = true;     // |l1 - l2| <= B <= l1 + l2: some solution touches the target
  bool exact = true;         // the returned pose touches the target (within 1e-9 of the lengths)
  double error = 0;          // |tip - target|
};

// Positions of the middle joint and the tip for `pose` (forward kinematics of the chain).
void TwoLinkForward(const TwoLinkChain& chain, const Eigen::Vector2d& anchor, double reference_angle, const TwoLinkPose& pose,
                    Eigen::Vector2d* middle, Eigen::Vector2d* tip);

// The chain's pose that brings its tip to `target` from `anchor`, the reference direction at
// world angle `reference_angle`. Of the two exact solutions, those within the limits; of
// those, the one nearest `previous` when given (the smaller joint-angle change), else the one
// whose middle joint lies further along `prefer_middle` when given (an elbow down, a knee
// outward), else the one with the smaller bend. When neither exact solution is within the limits, or the target is
// out of reach (too far: the limb points straight at it; too near: it folds), the pose within
// the limits whose tip comes nearest the target, with `exact` false. Never allocates; a
// `chain` that is not valid gives the rest pose with `exact` false.
TwoLinkResult SolveTwoLink(const TwoLinkChain& chain, const Eigen::Vector2d& anchor, double reference_angle,
                           const Eigen::Vector2d& target, const std::optional<TwoLinkPose>& previous = std::nullopt,
                           const std::optional<Eigen::Vector2d>& prefer_middle = std::nullopt);

// `a` wrapped into [-pi, pi].
double WrapAngle(double a);

}  // namespace geomocap::ik
