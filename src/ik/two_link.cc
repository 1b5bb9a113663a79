#include "geomocap/ik/two_link.h"

#include <algorithm>
#include <cmath>

namespace geomocap::ik {
namespace {

constexpr double kPi = std::numbers::pi;

bool InRange(double v, double lo, double hi) { return v >= lo - 1e-12 && v <= hi + 1e-12; }

// The value of [lo, hi] nearest the angle `a` on the circle (a range is an arc from lo to hi).
double ClampAngle(double a, double lo, double hi) {
  a = WrapAngle(a);
  if (InRange(a, lo, hi)) return a;
  const double to_lo = std::abs(WrapAngle(a - lo)), to_hi = std::abs(WrapAngle(a - hi));
  return to_lo <= to_hi ? lo : hi;
}

struct Candidate {
  TwoLinkPose pose;
  Eigen::Vector2d middle = Eigen::Vector2d::Zero(), tip = Eigen::Vector2d::Zero();
  double error = 0;
};

Candidate Evaluate(const TwoLinkChain& chain, const Eigen::Vector2d& anchor, double reference_angle, const TwoLinkPose& pose,
                   const Eigen::Vector2d& target) {
  Candidate c;
  c.pose = pose;
  TwoLinkForward(chain, anchor, reference_angle, pose, &c.middle, &c.tip);
  c.error = (c.tip - target).norm();
  return c;
}

// The best pose within the limits for link 1 held at `link1` (clamped): link 2 points at the
// target as far as the bend range lets it.
Candidate BestWithLink1(const TwoLinkChain& chain, const Eigen::Vector2d& anchor, double reference_angle, double link1,
                        const Eigen::Vector2d& target) {
  link1 = ClampAngle(link1, chain.link1_min, chain.link1_max);
  const double a1 = reference_angle + link1;
  const Eigen::Vector2d middle = anchor + chain.l1 * Eigen::Vector2d(std::cos(a1), std::sin(a1));
  const Eigen::Vector2d to_target = target - middle;
  const double bend = to_target.squaredNorm() > 0 ? std::atan2(to_target.y(), to_target.x()) - a1 : 0.0;
  return Evaluate(chain, anchor, reference_angle, {link1, ClampAngle(bend, chain.bend_min, chain.bend_max)}, target);
}

double Change(const TwoLinkPose& a, const TwoLinkPose& b) {
  return std::abs(WrapAngle(a.link1 - b.link1)) + std::abs(WrapAngle(a.bend - b.bend));
}

}  // namespace

double WrapAngle(double a) {
  if (a >= -kPi && a <= kPi) return a;
  a = std::remainder(a, 2 * kPi);
  return a;
}

bool TwoLinkChain::IsValid() const {
  auto ok_range = [](double lo, double hi) { return std::isfinite(lo) && std::isfinite(hi) && lo <= hi && lo >= -kPi - 1e-12 && hi <= kPi + 1e-12; };
  return std::isfinite(l1) && std::isfinite(l2) && l1 > 0 && l2 > 0 && ok_range(link1_min, link1_max) && ok_range(bend_min, bend_max);
}

void TwoLinkForward(const TwoLinkChain& chain, const Eigen::Vector2d& anchor, double reference_angle, const TwoLinkPose& pose,
                    Eigen::Vector2d* middle, Eigen::Vector2d* tip) {
  const double a1 = reference_angle + pose.link1, a2 = a1 + pose.bend;
  *middle = anchor + chain.l1 * Eigen::Vector2d(std::cos(a1), std::sin(a1));
  *tip = *middle + chain.l2 * Eigen::Vector2d(std::cos(a2), std::sin(a2));
}

TwoLinkResult SolveTwoLink(const TwoLinkChain& chain, const Eigen::Vector2d& anchor, double reference_angle,
                           const Eigen::Vector2d& target, const std::optional<TwoLinkPose>& previous,
                           const std::optional<Eigen::Vector2d>& prefer_middle) {
  TwoLinkResult out;
  if (!chain.IsValid() || !anchor.allFinite() || !target.allFinite() || !std::isfinite(reference_angle)) {
    out.exact = false;
    out.reachable = false;
    TwoLinkForward(chain, anchor, reference_angle, out.pose, &out.middle, &out.tip);
    out.error = (out.tip - target).norm();
    return out;
  }
  const double l1 = chain.l1, l2 = chain.l2;
  const Eigen::Vector2d p = target - anchor;
  const double b2 = p.squaredNorm();                          // (4.2)
  const double b = std::sqrt(b2);
  const double alpha = std::atan2(p.y(), p.x());             // (4.3)
  const double tolerance = 1e-9 * (l1 + l2);
  out.reachable = b <= l1 + l2 + tolerance && b >= std::abs(l1 - l2) - tolerance;

  Candidate best;
  bool have = false;
  auto consider = [&](const Candidate& c, bool exact_solution) {
    if (!InRange(c.pose.link1, chain.link1_min, chain.link1_max) || !InRange(c.pose.bend, chain.bend_min, chain.bend_max)) return;
    if (!have) {
      best = c, have = true;
      return;
    }
    // Exact solutions tie on error: the nearest to the previous frame, else the smaller bend.
    const bool tie = exact_solution && std::abs(c.error - best.error) <= tolerance;
    if (tie) {
      bool nearer = false;
      if (previous) {
        nearer = Change(c.pose, *previous) < Change(best.pose, *previous);
      } else if (prefer_middle) {
        nearer = c.middle.dot(*prefer_middle) > best.middle.dot(*prefer_middle);
      } else {
        nearer = std::abs(c.pose.bend) < std::abs(best.pose.bend);
      }
      if (nearer) best = c;
    } else if (c.error < best.error) {
      best = c;
    }
  };

  if (out.reachable && b > 0) {
    const double cos_beta = std::clamp((l1 * l1 - l2 * l2 + b2) / (2 * l1 * b), -1.0, 1.0);
    const double beta = std::acos(cos_beta);                                              // (4.4)
    const double theta2 = std::acos(std::clamp((l1 * l1 + l2 * l2 - b2) / (2 * l1 * l2), -1.0, 1.0));  // (4.6)
    // theta1 = alpha + beta (4.5): link 2 turns clockwise by pi - theta2; the mirror solution
    // alpha - beta turns it counter-clockwise.
    for (int side : {+1, -1}) {
      const TwoLinkPose pose{WrapAngle(alpha + side * beta - reference_angle), WrapAngle(-side * (kPi - theta2))};
      consider(Evaluate(chain, anchor, reference_angle, pose, target), true);
    }
  }
  if (!have) {
    // Nothing exact within the limits: the best pose inside them. Link 1 at either exact
    // direction, straight at the target, and at both ends of its range, each with link 2
    // turned as near the target as the bend range allows; this finds the optimum of the
    // two-dimensional problem on the range's boundary, where it lies when the exact solutions
    // are excluded.
    const double beta = b > 0 ? std::acos(std::clamp((l1 * l1 - l2 * l2 + b2) / (2 * l1 * b), -1.0, 1.0)) : 0.0;
    const double tries[] = {alpha + beta - reference_angle, alpha - beta - reference_angle, alpha - reference_angle,
                            chain.link1_min, chain.link1_max};
    for (double link1 : tries) consider(BestWithLink1(chain, anchor, reference_angle, link1, target), false);
    // A bend fixed at either end of its range with link 1 aimed to bring the tip nearest.
    for (double bend : {chain.bend_min, chain.bend_max}) {
      // The tip lies on a circle of radius |l1 + l2 e^{i bend}| around the anchor, at an angle
      // offset by that complex number's argument from link 1.
      const double rx = l1 + l2 * std::cos(bend), ry = l2 * std::sin(bend);
      const double link1 = WrapAngle(alpha - std::atan2(ry, rx) - reference_angle);
      const TwoLinkPose pose{ClampAngle(link1, chain.link1_min, chain.link1_max), bend};
      consider(Evaluate(chain, anchor, reference_angle, pose, target), false);
    }
  }
  out.pose = best.pose;
  out.middle = best.middle;
  out.tip = best.tip;
  out.error = best.error;
  out.exact = best.error <= 1e-6 * (l1 + l2);
  return out;
}

}  // namespace geomocap::ik
