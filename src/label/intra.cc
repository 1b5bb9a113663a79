#include "geomocap/label/intra.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <vector>

namespace geomocap::label {
namespace {

constexpr double kPi = std::numbers::pi;

struct Vec {
  double x = 0, y = 0;
};
Vec Sub(ImagePoint a, ImagePoint b) {
  return {static_cast<double>(a.x) - static_cast<double>(b.x), static_cast<double>(a.y) - static_cast<double>(b.y)};
}
double Norm(Vec v) { return std::hypot(v.x, v.y); }

// Everything one frame's classification reads, with the chosen points only.
class Frame {
 public:
  Frame(const IntraFeatures& f, const std::vector<int>& used) : f_(f), used_(used) {}

  ImagePoint P(int k) const { return f_.points[static_cast<size_t>(used_[static_cast<size_t>(k)])].position; }
  int size() const { return static_cast<int>(used_.size()); }

  // Skeleton distance between chosen points a and b; the straight line when the skeleton gives
  // none (a point that could not be linked), so that scores stay finite.
  double D(int a, int b) const {
    const size_t n = f_.points.size();
    const size_t i = static_cast<size_t>(used_[static_cast<size_t>(a)]), j = static_cast<size_t>(used_[static_cast<size_t>(b)]);
    const float g = f_.geodesic.size() == n * n ? f_.geodesic[i * n + j] : INFINITY;
    return std::isfinite(g) ? static_cast<double>(g) : Norm(Sub(P(a), P(b)));
  }
  double FromCog(int a) const {
    const size_t i = static_cast<size_t>(used_[static_cast<size_t>(a)]);
    const float g = f_.from_cog.size() == f_.points.size() ? f_.from_cog[i] : INFINITY;
    return std::isfinite(g) ? static_cast<double>(g) : Norm(Sub(P(a), f_.centre_of_gravity));
  }

  // The torso axis as a unit vector pointing away from `feet` (image up without an axis).
  Vec Up(ImagePoint feet) const {
    Vec u{0, -1};
    if (f_.torso_valid) u = {std::cos(static_cast<double>(f_.torso_angle)), std::sin(static_cast<double>(f_.torso_angle))};
    const Vec d = Sub(feet, f_.centre_of_gravity);
    if (u.x * d.x + u.y * d.y > 0) u = {-u.x, -u.y};
    return u;
  }
  // Of `among`, the point whose direction from the CoG is closest in angle to `up`.
  // When two points are within `tie_rad` of each other in angle (a hand raised beside the
  // head), the one geodesically closer to all the others is the head: the neck sits between
  // the arms, so the head's row of Table 2.2 has the smallest score.
  int Head(const std::vector<int>& among, Vec up, double tie_rad) const {
    std::vector<std::pair<double, int>> by_angle;
    for (int k : among) {
      const Vec d = Sub(P(k), f_.centre_of_gravity);
      const double len = Norm(d);
      const double c = len > 0 ? std::clamp((d.x * up.x + d.y * up.y) / len, -1.0, 1.0) : -1;
      by_angle.emplace_back(std::acos(c), k);
    }
    if (by_angle.empty()) return 0;
    std::stable_sort(by_angle.begin(), by_angle.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    if (by_angle.size() < 2 || by_angle[1].first - by_angle[0].first >= tie_rad) return by_angle[0].second;
    auto score = [&](int k) {
      double s = 0;
      for (int j = 0; j < size(); ++j) s += D(k, j);
      return s;
    };
    return score(by_angle[1].second) < score(by_angle[0].second) ? by_angle[1].second : by_angle[0].second;
  }
  // Positive on the image's right of the axis oriented by `up` (the subject's left).
  double Side(int k, Vec up) const {
    const Vec d = Sub(P(k), f_.centre_of_gravity);
    return up.x * d.y - up.y * d.x;
  }
  int Lowest(const std::vector<int>& among) const {
    return *std::max_element(among.begin(), among.end(), [&](int a, int b) { return P(a).y < P(b).y; });
  }

  HandTestResult Tests(int c, int foot, double tau) const {
    HandTestInput in;
    in.l1 = FromCog(foot);
    in.l2 = FromCog(c);
    in.dy = static_cast<double>(P(foot).y) - static_cast<double>(P(c).y);
    in.cog_down = static_cast<double>(f_.silhouette_bottom) - static_cast<double>(f_.centre_of_gravity.y);
    in.c_y = P(c).y;
    in.cog_y = f_.centre_of_gravity.y;
    return RunHandTests(in, tau);
  }

  const IntraFeatures& f_;
  const std::vector<int>& used_;
};

void Set(const Frame& fr, int k, Extremity e, LabelledFrame* out) {
  LabelledPoint& l = out->labels[static_cast<size_t>(e)];
  l.present = true;
  l.position = fr.P(k);
  l.source = fr.used_[static_cast<size_t>(k)];
  l.intensity = fr.f_.points[static_cast<size_t>(l.source)].intensity;
}

// Left/right within a pair by side of the torso axis; one point by its own side.
void SetPair(const Frame& fr, const std::vector<int>& pts, Vec up, Extremity left, Extremity right,
             LabelledFrame* out) {
  if (pts.size() == 1) {
    Set(fr, pts[0], fr.Side(pts[0], up) > 0 ? left : right, out);
  } else if (pts.size() == 2) {
    const bool first_left = fr.Side(pts[0], up) >= fr.Side(pts[1], up);
    Set(fr, pts[first_left ? 0 : 1], left, out);
    Set(fr, pts[first_left ? 1 : 0], right, out);
  }
}

void SetJoinedFeet(const Frame& fr, int k, LabelledFrame* out) {
  Set(fr, k, Extremity::kLeftFoot, out);
  Set(fr, k, Extremity::kRightFoot, out);
  out->feet_joined = true;
}

// Verification of the feet hypothesis (the "hypothesis-verification stage" of thesis 4.1.2):
// the lowest point touches the floor and is a foot; a feet-group point that passes the hand
// tests of eq 2.16-2.18 against it gives its place to the lowest point of the head-hands group
// that fails them. Scores alone mistake a hand for a foot when the legs are foreshortened
// (seated, crouched) and the arms hang low.
void VerifyFeet(const Frame& fr, double tau, std::vector<int>* feet, std::vector<int>* upper) {
  std::vector<int> all = *feet;
  all.insert(all.end(), upper->begin(), upper->end());
  const int lowest = fr.Lowest(all);
  auto swap_in = [&](size_t feet_slot, int k) {
    std::replace(upper->begin(), upper->end(), k, (*feet)[feet_slot]);
    (*feet)[feet_slot] = k;
  };
  if (std::find(feet->begin(), feet->end(), lowest) == feet->end()) {
    // The lowest point replaces the feet member that looks more like a hand.
    const HandTestResult t0 = fr.Tests((*feet)[0], lowest, tau), t1 = fr.Tests((*feet)[1], lowest, tau);
    swap_in(t0.affirmative >= t1.affirmative ? 0 : 1, lowest);
  }
  const size_t other = (*feet)[0] == lowest ? 1 : 0;
  if (!fr.Tests((*feet)[other], lowest, tau).hand) return;
  int best = -1;
  for (int k : *upper) {
    if (fr.Tests(k, lowest, tau).hand) continue;
    if (best < 0 || fr.P(k).y > fr.P(best).y) best = k;
  }
  if (best >= 0) swap_in(other, best);
}

}  // namespace

std::string_view ConfigurationName(Configuration c) {
  switch (c) {
    case Configuration::kNone: return "none";
    case Configuration::kSingle: return "single";
    case Configuration::kHeadFeet: return "head-feet";
    case Configuration::kHeadHandFeet: return "head-hand-feet";
    case Configuration::kHeadFootFoot: return "head-foot-foot";
    case Configuration::kHeadHandHandFeet: return "head-hand-hand-feet";
    case Configuration::kHeadHandFootFoot: return "head-hand-foot-foot";
    case Configuration::kHeadHandHandFootFoot: return "head-hand-hand-foot-foot";
  }
  return "?";
}

HandTestResult RunHandTests(const HandTestInput& in, double tau_fraction) {
  HandTestResult r;
  r.farther_than_leg = in.l2 > in.l1 + tau_fraction * in.l1;
  r.high_above_foot = in.dy > 0.5 * in.cog_down;
  r.above_cog = in.c_y < in.cog_y;
  r.affirmative = int{r.farther_than_leg} + int{r.high_above_foot} + int{r.above_cog};
  r.hand = r.affirmative >= 2;
  return r;
}

bool IntraOptions::IsValid(std::string* error) const {
  if (!(tau_fraction >= 0 && tau_fraction <= 10)) {
    if (error) *error = "tau_fraction must be in [0, 10]";
    return false;
  }
  if (max_points < 1) {
    if (error) *error = "max_points must be at least 1";
    return false;
  }
  return true;
}

void LabelIntra(const IntraFeatures& f, const IntraOptions& options, LabelledFrame* out) {
  *out = LabelledFrame{};
  out->frame = f.frame;
  out->loops = std::max(0, f.loops);
  // The strongest max_points points, kept in their input order.
  std::vector<int> used(f.points.size());
  std::iota(used.begin(), used.end(), 0);
  const size_t limit = static_cast<size_t>(std::max(1, options.max_points));
  if (used.size() > limit) {
    std::stable_sort(used.begin(), used.end(), [&](int a, int b) {
      return f.points[static_cast<size_t>(a)].intensity > f.points[static_cast<size_t>(b)].intensity;
    });
    used.resize(limit);
    std::sort(used.begin(), used.end());
  }
  out->points_used = static_cast<int>(used.size());
  out->reliability = std::min(10, 5 + out->points_used + out->loops);
  const Frame fr(f, used);
  const int n = fr.size();
  if (n == 0) return;
  std::vector<int> all(static_cast<size_t>(n));
  std::iota(all.begin(), all.end(), 0);

  if (n == 1) {
    out->configuration = Configuration::kSingle;
    if (fr.P(0).y < f.centre_of_gravity.y) Set(fr, 0, Extremity::kHead, out);
    else SetJoinedFeet(fr, 0, out);
    return;
  }

  if (n >= 5) {
    // Table 2.2: the two highest row sums are the feet.
    std::vector<double> score(static_cast<size_t>(n), 0);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) score[static_cast<size_t>(i)] += fr.D(i, j);
    }
    std::vector<int> order = all;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[static_cast<size_t>(a)] > score[static_cast<size_t>(b)]; });
    std::vector<int> feet{order[0], order[1]};
    std::vector<int> upper{order[2], order[3], order[4]};
    if (options.verify_feet) VerifyFeet(fr, options.tau_fraction, &feet, &upper);
    const ImagePoint a = fr.P(feet[0]), b = fr.P(feet[1]);
    const Vec up = fr.Up(ImagePoint{0.5f * (a.x + b.x), 0.5f * (a.y + b.y)});
    const int head = fr.Head(upper, up, options.head_tie_deg * kPi / 180.0);
    std::vector<int> hands;
    for (int k : upper) {
      if (k != head) hands.push_back(k);
    }
    Set(fr, head, Extremity::kHead, out);
    SetPair(fr, hands, up, Extremity::kLeftHand, Extremity::kRightHand, out);
    SetPair(fr, feet, up, Extremity::kLeftFoot, Extremity::kRightFoot, out);
    out->configuration = Configuration::kHeadHandHandFootFoot;
    return;
  }

  // 2-4 points: the lowest touches the floor and is a foot; the head is chosen among the rest.
  const int foot = fr.Lowest(all);
  const Vec up = fr.Up(fr.P(foot));
  std::vector<int> rest;
  for (int k : all) {
    if (k != foot) rest.push_back(k);
  }
  const int head = fr.Head(rest, up, options.head_tie_deg * kPi / 180.0);
  Set(fr, head, Extremity::kHead, out);
  std::vector<int> others;
  for (int k : rest) {
    if (k != head) others.push_back(k);
  }
  if (others.empty()) {
    SetJoinedFeet(fr, foot, out);
    out->configuration = Configuration::kHeadFeet;
    return;
  }
  std::vector<HandTestResult> tests;
  for (int c : others) tests.push_back(fr.Tests(c, foot, options.tau_fraction));
  std::vector<int> hands, feet{foot};
  for (size_t k = 0; k < others.size(); ++k) (tests[k].hand ? hands : feet).push_back(others[k]);
  if (others.size() == 2 && hands.empty()) {
    // Two feet besides the lowest point cannot be: the more hand-like one (more affirmative
    // tests, then the higher) is a hand.
    const bool first = tests[0].affirmative != tests[1].affirmative ? tests[0].affirmative > tests[1].affirmative
                                                                    : fr.P(others[0]).y <= fr.P(others[1]).y;
    hands = {others[first ? 0 : 1]};
    feet = {foot, others[first ? 1 : 0]};
  }
  SetPair(fr, hands, up, Extremity::kLeftHand, Extremity::kRightHand, out);
  if (feet.size() == 1) SetJoinedFeet(fr, foot, out);
  else SetPair(fr, feet, up, Extremity::kLeftFoot, Extremity::kRightFoot, out);
  if (n == 3) {
    out->configuration = hands.empty() ? Configuration::kHeadFootFoot : Configuration::kHeadHandFeet;
  } else {
    out->configuration = hands.size() == 2 ? Configuration::kHeadHandHandFeet : Configuration::kHeadHandFootFoot;
  }
}

void AppendTrackRows(const LabelledFrame& frame, std::string* out) {
  char line[160];
  for (int k = 0; k < kNumExtremities; ++k) {
    const LabelledPoint& l = frame.labels[static_cast<size_t>(k)];
    if (!l.present) continue;
    const int len = std::snprintf(line, sizeof line, "%d,%s,%.1f,%.1f,%.3f,%d\n", frame.frame,
                                  kExtremityNames[static_cast<size_t>(k)].data(), static_cast<double>(l.position.x),
                                  static_cast<double>(l.position.y), static_cast<double>(l.intensity), frame.reliability);
    if (len > 0) out->append(line, static_cast<size_t>(std::min<int>(len, static_cast<int>(sizeof line) - 1)));
  }
}

}  // namespace geomocap::label
