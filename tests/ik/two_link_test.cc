// The planar two-link solver against forward kinematics over the reachable range, the thesis's
// equations written out, the choice between the two solutions (limits, then the previous frame),
// limits that exclude both (against a brute-force search of the allowed poses), and targets out
// of reach (too far, too near).
#include "geomocap/ik/two_link.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace geomocap::ik {
namespace {

constexpr double kPi = std::numbers::pi;
double Deg(double d) { return d * kPi / 180; }

bool Within(const TwoLinkChain& c, const TwoLinkPose& p) {
  return p.link1 >= c.link1_min - 1e-9 && p.link1 <= c.link1_max + 1e-9 && p.bend >= c.bend_min - 1e-9 && p.bend <= c.bend_max + 1e-9;
}

Eigen::Vector2d Tip(const TwoLinkChain& c, const Eigen::Vector2d& anchor, double ref, const TwoLinkPose& p) {
  Eigen::Vector2d m, t;
  TwoLinkForward(c, anchor, ref, p, &m, &t);
  return t;
}

TEST(TwoLink, ReachesEveryReachableTargetAndOneSolutionIsTheOriginalPose) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi), length(0.3, 2.0), coord(-5, 5);
  for (int trial = 0; trial < 2000; ++trial) {
    TwoLinkChain c;
    c.l1 = length(rng), c.l2 = length(rng);
    const Eigen::Vector2d anchor(coord(rng), coord(rng));
    const double ref = angle(rng);
    const TwoLinkPose truth{angle(rng), angle(rng)};
    const Eigen::Vector2d target = Tip(c, anchor, ref, truth);
    const TwoLinkResult r = SolveTwoLink(c, anchor, ref, target, truth);
    ASSERT_TRUE(r.reachable) << trial;
    ASSERT_TRUE(r.exact) << trial << " error " << r.error;
    EXPECT_LT((r.tip - target).norm(), 1e-9 * (c.l1 + c.l2) + 1e-12) << trial;
    // With the truth as the previous frame, the solver returns the truth itself (the other
    // solution is its mirror), up to the degenerate straight / folded limb.
    if (std::abs(std::sin(truth.bend)) > 1e-3) {
      EXPECT_NEAR(WrapAngle(r.pose.link1 - truth.link1), 0, 1e-7) << trial;
      EXPECT_NEAR(WrapAngle(r.pose.bend - truth.bend), 0, 1e-7) << trial;
    }
    EXPECT_LT((r.middle - (anchor + c.l1 * Eigen::Vector2d(std::cos(ref + r.pose.link1), std::sin(ref + r.pose.link1)))).norm(), 1e-9);
  }
}

TEST(TwoLink, FollowsTheThesisEquations) {
  // Anchor at the origin, reference along +X: theta1 = alpha + beta (4.5) is link 1's
  // direction and theta2 (4.6) the interior angle at the middle joint.
  TwoLinkChain c;
  c.l1 = 3, c.l2 = 2;
  c.bend_max = 0;  // the alpha + beta branch only (link 2 turns clockwise)
  const double xp = 2.5, yp = 3.0;
  const double b2 = xp * xp + yp * yp, b = std::sqrt(b2);
  const double alpha = std::atan2(yp, xp);
  const double beta = std::acos((c.l1 * c.l1 - c.l2 * c.l2 + b2) / (2 * c.l1 * b));
  const double theta2 = std::acos((c.l1 * c.l1 + c.l2 * c.l2 - b2) / (2 * c.l1 * c.l2));
  const TwoLinkResult r = SolveTwoLink(c, {0, 0}, 0, {xp, yp});
  ASSERT_TRUE(r.exact);
  EXPECT_NEAR(r.pose.link1, alpha + beta, 1e-12);
  EXPECT_NEAR(r.pose.bend, -(kPi - theta2), 1e-12);
  // The interior angle between the links at the middle joint is theta2.
  const Eigen::Vector2d to_anchor = -r.middle, to_tip = r.tip - r.middle;
  EXPECT_NEAR(std::acos(to_anchor.dot(to_tip) / (to_anchor.norm() * to_tip.norm())), theta2, 1e-12);
}

TEST(TwoLink, KeepsTheSolutionWithinTheLimitsThenTheNearestToThePreviousFrame) {
  TwoLinkChain elbow;  // a left arm in the image: the elbow bends one way only
  elbow.l1 = 0.3, elbow.l2 = 0.28;
  elbow.bend_min = 0, elbow.bend_max = Deg(150);
  const Eigen::Vector2d target(0.35, -0.2);
  const TwoLinkResult r = SolveTwoLink(elbow, {0, 0}, 0, target);
  ASSERT_TRUE(r.exact);
  EXPECT_GT(r.pose.bend, 0);
  EXPECT_TRUE(Within(elbow, r.pose));
  // Mirror the range: the other solution.
  TwoLinkChain mirrored = elbow;
  mirrored.bend_min = -Deg(150), mirrored.bend_max = 0;
  const TwoLinkResult m = SolveTwoLink(mirrored, {0, 0}, 0, target);
  ASSERT_TRUE(m.exact);
  EXPECT_LT(m.pose.bend, 0);
  EXPECT_NEAR(m.pose.bend, -r.pose.bend, 1e-9);
  // Both allowed: the previous frame decides, and without one the smaller |bend| (equal here:
  // mirror solutions), so check the previous-frame rule both ways.
  TwoLinkChain free = elbow;
  free.bend_min = -kPi;
  const TwoLinkResult near_pos = SolveTwoLink(free, {0, 0}, 0, target, r.pose);
  const TwoLinkResult near_neg = SolveTwoLink(free, {0, 0}, 0, target, m.pose);
  EXPECT_NEAR(near_pos.pose.bend, r.pose.bend, 1e-9);
  EXPECT_NEAR(near_neg.pose.bend, m.pose.bend, 1e-9);
  // Without a previous frame, a preferred side for the middle joint (an elbow down).
  for (double dir : {-1.0, 1.0}) {
    const TwoLinkResult pref = SolveTwoLink(free, {0, 0}, 0, {0.3, 0.1}, std::nullopt, Eigen::Vector2d(0, dir));
    ASSERT_TRUE(pref.exact);
    EXPECT_GT(pref.middle.y() * dir, 0.1 * dir * dir) << "middle joint on the preferred side " << dir;
  }
}

TEST(TwoLink, LimitsThatExcludeBothSolutionsGiveTheBestAllowedPose) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi), coord(-1.2, 1.2), width(0.2, 2.5);
  int excluded = 0;
  for (int trial = 0; trial < 300; ++trial) {
    TwoLinkChain c;
    c.l1 = 0.6, c.l2 = 0.5;
    const double lo1 = angle(rng), lo2 = angle(rng);
    c.link1_min = lo1, c.link1_max = std::min(kPi, lo1 + width(rng));
    c.bend_min = lo2, c.bend_max = std::min(kPi, lo2 + width(rng));
    const Eigen::Vector2d target(coord(rng), coord(rng));
    const TwoLinkResult r = SolveTwoLink(c, {0, 0}, 0.4, target);
    ASSERT_TRUE(Within(c, r.pose)) << trial << ": the result left the limits";
    if (r.exact) continue;
    ++excluded;
    // Brute force over the allowed box: no grid pose may come nearer than the solver's (the
    // grid's best is never below the true optimum, which the solver must reach).
    double best = 1e9;
    for (int i = 0; i <= 200; ++i) {
      for (int j = 0; j <= 200; ++j) {
        const TwoLinkPose p{c.link1_min + (c.link1_max - c.link1_min) * i / 200.0, c.bend_min + (c.bend_max - c.bend_min) * j / 200.0};
        best = std::min(best, (Tip(c, {0, 0}, 0.4, p) - target).norm());
      }
    }
    EXPECT_LE(r.error, best + 1e-9) << trial;
  }
  EXPECT_GT(excluded, 100) << "the test must exercise the excluded case";
}

TEST(TwoLink, TargetsOutOfReachStretchOrFoldTheLimbTowardThem) {
  TwoLinkChain c;
  c.l1 = 1.0, c.l2 = 0.8;
  // Too far: the limb points straight at the target, its tip on the anchor-target line.
  const Eigen::Vector2d far(3, 4);
  TwoLinkResult r = SolveTwoLink(c, {0, 0}, 0, far);
  EXPECT_FALSE(r.reachable);
  EXPECT_FALSE(r.exact);
  EXPECT_NEAR(r.pose.bend, 0, 1e-9);
  EXPECT_NEAR(r.error, 5 - 1.8, 1e-9);
  EXPECT_NEAR(r.tip.x() / r.tip.y(), 0.75, 1e-9);
  // Too near (inside |l1 - l2|): folded as far as allowed, the tip toward the target.
  const Eigen::Vector2d near(0.1, 0);
  r = SolveTwoLink(c, {0, 0}, 0, near);
  EXPECT_FALSE(r.reachable);
  EXPECT_NEAR(std::abs(r.pose.bend), kPi, 1e-6);
  EXPECT_NEAR(r.error, 0.1, 1e-6);
  // A straight-limb-only range (a locked knee) cannot fold: it still reaches as near as it can.
  c.bend_min = c.bend_max = 0;
  r = SolveTwoLink(c, {0, 0}, 0, {1.0, 0});
  EXPECT_NEAR(r.pose.bend, 0, 1e-12);
  EXPECT_NEAR(r.error, 0.8, 1e-9);
}

TEST(TwoLink, InvalidChainsAndInputsGiveTheRestPoseFlagged) {
  TwoLinkChain c;
  c.l1 = 0;
  EXPECT_FALSE(c.IsValid());
  TwoLinkResult r = SolveTwoLink(c, {0, 0}, 0, {1, 0});
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.pose.link1, 0);
  c.l1 = 1;
  c.bend_min = 1, c.bend_max = 0;
  EXPECT_FALSE(c.IsValid());
  c.bend_min = -1;
  ASSERT_TRUE(c.IsValid());
  r = SolveTwoLink(c, {0, 0}, 0, {std::nan(""), 0});
  EXPECT_FALSE(r.exact);
  EXPECT_FALSE(r.reachable);
}

}  // namespace
}  // namespace geomocap::ik
