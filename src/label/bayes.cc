#include "geomocap/label/bayes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace geomocap::label {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kHead = 0, kLeftHand = 1, kRightHand = 2, kLeftFoot = 3, kRightFoot = 4;

bool IsHand(int c) { return c == kLeftHand || c == kRightHand; }
int Partner(int c) { return c == kLeftHand ? kRightHand : c == kRightHand ? kLeftHand : c == kLeftFoot ? kRightFoot : c == kRightFoot ? kLeftFoot : -1; }

bool Finite(ImagePoint p) { return std::isfinite(p.x) && std::isfinite(p.y); }

double Gaussian2(double du, double dv, double su, double sv) {
  const double a = du / su, b = dv / sv;
  return std::exp(-0.5 * (a * a + b * b));
}

bool Positive2(const std::array<double, 2>& v) { return v[0] > 0 && v[1] > 0 && std::isfinite(v[0]) && std::isfinite(v[1]); }
bool Finite2(const std::array<double, 2>& v) { return std::isfinite(v[0]) && std::isfinite(v[1]); }

}  // namespace

bool TrackingProfile::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  bool any = false;
  for (int k = 0; k < kNumClasses; ++k) {
    const ClassProfile& c = classes[static_cast<size_t>(k)];
    const std::string field = "classes." + std::string(kExtremityNames[static_cast<size_t>(k)]);
    if (!c.enabled) continue;
    any = true;
    if (!(c.prior > 0 && c.prior <= 1)) return fail(field + ".prior must be in (0, 1]");
    if (!Positive2(c.walk_sigma)) return fail(field + ".walk_sigma must be two positive numbers");
    if (!Positive2(c.map_sigma)) return fail(field + ".map_sigma must be two positive numbers");
    if (!Finite2(c.map_centre)) return fail(field + ".map_centre must be two finite numbers");
    if (!Finite2(c.shoulder)) return fail(field + ".shoulder must be two finite numbers");
    if (!(c.reach >= 0 && std::isfinite(c.reach))) return fail(field + ".reach must be >= 0");
    if (!(c.cone_deg >= 0 && c.cone_deg <= 360)) return fail(field + ".cone_deg must be in [0, 360]");
  }
  if (!any) return fail("classes: no class is enabled");
  std::array<bool, kNumClasses> seen{};
  for (int k : order) {
    if (k < 0 || k >= kNumClasses || seen[static_cast<size_t>(k)]) return fail("order must list every class once");
    seen[static_cast<size_t>(k)] = true;
  }
  if (!(gate_hard > 0 && gate_hard <= 1)) return fail("gating.hard must be in (0, 1]");
  if (!(gate_soft > 0 && gate_soft <= gate_hard)) return fail("gating.soft must be in (0, gating.hard]");
  if (!(soft_intensity >= 0 && std::isfinite(soft_intensity))) return fail("gating.soft_intensity must be >= 0");
  if (!(m_a >= 0 && m_b > m_a && std::isfinite(m_b))) return fail("detection.m_a and m_b must satisfy 0 <= m_a < m_b");
  if (!(delta_2 >= 0 && delta_2 < 1)) return fail("detection.delta_2 must be in [0, 1)");
  if (!(margin >= 0 && margin < 1)) return fail("margin must be in [0, 1)");
  return true;
}

double PriorMaps::At(int cls, ImagePoint z) const {
  if (!valid || cls < 0 || cls >= kNumClasses || !classes[static_cast<size_t>(cls)].enabled || !Finite(z)) return 0;
  const ClassProfile& c = classes[static_cast<size_t>(cls)];
  const double dx = static_cast<double>(z.x) - static_cast<double>(cog.x);
  const double dy = static_cast<double>(z.y) - static_cast<double>(cog.y);
  const double u = dx * right_x + dy * right_y, v = dx * up_x + dy * up_y;  // torso frame, pixels
  const double slack = margin * h;
  const ImagePoint& mu = centre[static_cast<size_t>(cls)];
  const double mx = static_cast<double>(z.x) - static_cast<double>(mu.x);
  const double my = static_cast<double>(z.y) - static_cast<double>(mu.y);
  if (cls == kHead) {
    // The pie slice: within cone/2 of the torso axis (towards the head), and r <= CoG_up.
    const double r = std::hypot(u, v);
    if (r > cog_up + slack) return 0;
    const double angle = std::atan2(u, v);  // 0 along the axis
    if (std::abs(angle) > 0.5 * c.cone_deg * kPi / 180.0) return 0;
    return Gaussian2(mx * right_x + my * right_y, mx * up_x + my * up_y, c.map_sigma[0] * h, c.map_sigma[1] * h);
  }
  if (IsHand(cls)) {
    const double su = c.shoulder[0] * h, sv = c.shoulder[1] * h;
    if (std::hypot(u - su, v - sv) > c.reach * h + slack) return 0;
    return Gaussian2(mx * right_x + my * right_y, mx * up_x + my * up_y, c.map_sigma[0] * h, c.map_sigma[1] * h);
  }
  // Feet: image axes; below the CoG, above the floor, within the leg length.
  if (dy < 0 || static_cast<double>(z.y) > bottom_y + slack) return 0;
  if (std::hypot(dx, dy) > c.reach * cog_down + slack) return 0;
  return Gaussian2(mx, my, c.map_sigma[0] * h, c.map_sigma[1] * h);
}

PriorMaps BuildPriorMaps(const SilhouetteMeasures& m, const TrackingProfile& profile) {
  PriorMaps maps;
  maps.classes = profile.classes;
  maps.margin = profile.margin;
  const double h = static_cast<double>(m.height);
  if (!(h > 1) || !Finite(m.centre_of_gravity) || !std::isfinite(m.head_limit_y) || !std::isfinite(m.bottom_y)) return maps;
  maps.valid = true;
  maps.h = h;
  maps.cog = m.centre_of_gravity;
  maps.bottom_y = static_cast<double>(m.bottom_y);
  if (m.torso_valid && std::isfinite(m.torso_angle)) {
    double ux = std::cos(static_cast<double>(m.torso_angle)), uy = std::sin(static_cast<double>(m.torso_angle));
    if (uy > 0) ux = -ux, uy = -uy;  // towards the top of the image: the head
    maps.up_x = ux;
    maps.up_y = uy;
  }
  // Right-handed in the image: rotating "up" (0, -1) by +90 degrees on screen gives (1, 0).
  maps.right_x = -maps.up_y;
  maps.right_y = maps.up_x;
  const double cx = static_cast<double>(m.centre_of_gravity.x), cy = static_cast<double>(m.centre_of_gravity.y);
  // The head point: the torso axis through the CoG meets the head height limit's row.
  const double rise = cy - static_cast<double>(m.head_limit_y);
  maps.cog_up = rise > 0 ? rise / std::max(0.2, -maps.up_y) : 0;
  maps.cog_down = std::max(0.0, static_cast<double>(m.bottom_y) - cy);
  const double hx = cx + maps.up_x * maps.cog_up, hy = cy + maps.up_y * maps.cog_up;
  for (int k = 0; k < kNumClasses; ++k) {
    const ClassProfile& c = profile.classes[static_cast<size_t>(k)];
    const double a = c.map_centre[0] * h, b = c.map_centre[1] * h;
    double x = 0, y = 0;
    if (k == kHead) {
      x = hx + a * maps.right_x + b * maps.up_x;
      y = hy + a * maps.right_y + b * maps.up_y;
    } else if (IsHand(k)) {
      x = cx + a * maps.right_x + b * maps.up_x;
      y = cy + a * maps.right_y + b * maps.up_y;
    } else {
      x = cx + a;
      y = cy - b;
    }
    maps.centre[static_cast<size_t>(k)] = ImagePoint{static_cast<float>(x), static_cast<float>(y)};
  }
  return maps;
}

double RandomWalk(const ClassProfile& c, double h, ImagePoint previous, ImagePoint z) {
  if (!Finite(previous) || !Finite(z) || !(h > 0)) return 0;
  return Gaussian2(static_cast<double>(z.x) - static_cast<double>(previous.x), static_cast<double>(z.y) - static_cast<double>(previous.y),
                   c.walk_sigma[0] * h, c.walk_sigma[1] * h);
}

std::string_view LabelStateName(LabelState s) {
  switch (s) {
    case LabelState::kTracked: return "tracked";
    case LabelState::kDetected: return "detected";
    case LabelState::kInferred: return "inferred";
    case LabelState::kNone: break;
  }
  return "none";
}

bool TrackerOptions::IsValid(std::string* error) const {
  if (!profile.IsValid(error)) return false;
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (hold_frames < 0 || hold_frames > 1000) return fail("hold_frames must be in [0, 1000]");
  if (!(track_min_intensity >= 0 && track_min_intensity < 1)) return fail("track_min_intensity must be in [0, 1) (of the silhouette height)");
  if (!(swap_ratio >= 1 && std::isfinite(swap_ratio))) return fail("swap_ratio must be >= 1");
  if (swap_frames < 1) return fail("swap_frames must be >= 1");
  if (head_first_after < 0) return fail("head_first_after must be >= 0");
  if (!(head_first_max_intensity > 0)) return fail("head_first_max_intensity must be positive");
  if (!(fps > 0 && std::isfinite(fps))) return fail("fps must be positive");
  if (smoothing.enabled && !(smoothing.min_cutoff_hz > 0 && smoothing.beta >= 0 && smoothing.d_cutoff_hz > 0)) {
    return fail("One Euro: min_cutoff_hz and d_cutoff_hz must be positive, beta >= 0");
  }
  return true;
}

BayesTracker::BayesTracker(const TrackerOptions& options) : options_(options) {}

Status BayesTracker::Validate() const {
  std::string why;
  if (!options_.IsValid(&why)) return InvalidArgumentError("tracker options ('" + options_.profile.name + "'): " + why);
  return Status::Ok();
}

void BayesTracker::Reset() {
  has_previous_ = false;
  previous_ = TrackedFrame{};
  lost_for_.fill(0);
  swap_votes_.fill(0);
  head_lost_ = 0;
  euro_.fill(Euro{});
}

void BayesTracker::Classify(const BayesObservation& obs, TrackedFrame* out) {
  const TrackingProfile& p = options_.profile;
  const size_t n = obs.candidates.size();
  taken_.assign(n, 0);
  // p(z|w) of every candidate for every class, once: the thesis's "five exponentials" per
  // candidate; the passes below only compare.
  map_.resize(n * kNumClasses);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < kNumClasses; ++k) map_[i * kNumClasses + static_cast<size_t>(k)] = maps_.At(k, obs.candidates[i].position);
  }
  const double h = maps_.h;
  auto assign = [&](int k, size_t i, LabelState state, double score) {
    TrackedLabel& l = out->labels[static_cast<size_t>(k)];
    l.state = state;
    l.position = obs.candidates[i].position;
    l.intensity = obs.candidates[i].intensity;
    l.source = static_cast<int>(i);
    l.score = score;
    taken_[i] = 1;
  };
  // Tracking step for class k, one gating pass; only classes labelled in the previous frame.
  auto track = [&](int k, int pass) {
    const ClassProfile& c = p.classes[static_cast<size_t>(k)];
    if (!has_previous_ || !c.enabled || out->present(k)) return;
    const TrackedLabel& before = previous_.labels[static_cast<size_t>(k)];
    if (before.state == LabelState::kNone || before.state == LabelState::kInferred) return;
    const double gate = pass == 0 ? p.gate_hard : p.gate_soft;
    double best = 0;
    size_t best_i = n;
    for (size_t i = 0; i < n; ++i) {
      if (taken_[i]) continue;
      const Candidate& z = obs.candidates[i];
      if (pass == 1 && !(static_cast<double>(z.intensity) >= p.soft_intensity * h)) continue;
      if (k != kHead && !(static_cast<double>(z.intensity) >= options_.track_min_intensity * h)) continue;
      const double map = map_[i * kNumClasses + static_cast<size_t>(k)];
      if (!(map > gate)) continue;  // the product cannot pass either: the walk is at most 1
      const double evidence = map * RandomWalk(c, h, before.position, z.position);
      if (!(evidence > gate)) continue;
      const double posterior = evidence * c.prior;
      if (posterior > best) best = posterior, best_i = i;
    }
    if (best_i < n) assign(k, best_i, LabelState::kTracked, best);
  };
  // Detection step for class k: the maximum of p(z|w) P(w) over what is left.
  auto detect = [&](int k, double max_intensity) {
    const ClassProfile& c = p.classes[static_cast<size_t>(k)];
    if (!c.enabled || out->present(k)) return;
    double best = 0;
    size_t best_i = n;
    for (size_t i = 0; i < n; ++i) {
      if (taken_[i]) continue;
      const double intensity = static_cast<double>(obs.candidates[i].intensity);
      if (!(intensity >= p.m_a * h) || intensity > max_intensity * h) continue;  // eq 3.13
      const double map = map_[i * kNumClasses + static_cast<size_t>(k)];
      if (!(map > p.delta_2)) continue;         // eq 3.17: noise
      const double posterior = map * c.prior;   // p(I|w) is the same for every class (eq 3.12)
      if (posterior > best) best = posterior, best_i = i;
    }
    if (best_i < n) assign(k, best_i, LabelState::kDetected, best);
  };
  if (options_.head_first_after > 0 && head_lost_ >= options_.head_first_after) {
    track(kHead, 0);
    track(kHead, 1);
    detect(kHead, options_.head_first_max_intensity);
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (int k : p.order) track(k, pass);
  }
  // Detection: what tracking left, against the classes left, in the same order.
  for (int k : p.order) detect(k, std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < n; ++i) out->noise += taken_[i] ? 0 : 1;

  if (options_.joined_feet) {
    for (int k : {kLeftFoot, kRightFoot}) {
      const int other = Partner(k);
      if (!p.classes[static_cast<size_t>(k)].enabled || out->present(k) || !out->present(other)) continue;
      const TrackedLabel& found = out->labels[static_cast<size_t>(other)];
      if (found.state == LabelState::kInferred) continue;
      if (maps_.At(k, found.position) > p.delta_2) {
        TrackedLabel& l = out->labels[static_cast<size_t>(k)];
        l = found;
        l.score = maps_.At(k, found.position) * p.classes[static_cast<size_t>(k)].prior;
      }
    }
  }
}

void BayesTracker::RepairSwaps(TrackedFrame* out) {
  const std::array<std::array<int, 2>, 2> pairs{{{kLeftHand, kRightHand}, {kLeftFoot, kRightFoot}}};
  for (size_t q = 0; q < pairs.size(); ++q) {
    const int a = pairs[q][0], b = pairs[q][1];
    TrackedLabel& la = out->labels[static_cast<size_t>(a)];
    TrackedLabel& lb = out->labels[static_cast<size_t>(b)];
    if (la.state == LabelState::kNone || lb.state == LabelState::kNone || la.source == lb.source) {
      swap_votes_[q] = 0;
      continue;
    }
    const double kept = maps_.At(a, la.position) * maps_.At(b, lb.position);
    const double swapped = maps_.At(a, lb.position) * maps_.At(b, la.position);
    if (swapped > 0 && swapped >= options_.swap_ratio * kept) {
      if (++swap_votes_[q] >= options_.swap_frames) {
        std::swap(la, lb);
        swap_votes_[q] = 0;
      }
    } else {
      swap_votes_[q] = 0;
    }
  }
}

void BayesTracker::FillGaps(TrackedFrame* out) {
  for (int k = 0; k < kNumClasses; ++k) {
    const size_t ku = static_cast<size_t>(k);
    if (out->present(k)) {
      lost_for_[ku] = 0;
      continue;
    }
    const TrackedLabel& before = previous_.labels[ku];
    if (options_.hold_frames <= 0 || !has_previous_ || before.state == LabelState::kNone) continue;
    if (++lost_for_[ku] > options_.hold_frames) continue;
    TrackedLabel& l = out->labels[ku];
    l = before;
    l.state = LabelState::kInferred;
    l.source = -1;
  }
}

void BayesTracker::Smooth(TrackedFrame* out) {
  // One Euro (Casiez et al. 2012): a low-pass whose cutoff rises with the speed, so slow motion
  // is smoothed and fast motion lags little. Restarted whenever a label disappears.
  const OneEuroOptions& o = options_.smoothing;
  const double dt = 1.0 / options_.fps;
  auto alpha = [&](double cutoff) {
    const double tau = 1.0 / (2 * kPi * cutoff);
    return 1.0 / (1.0 + tau / dt);
  };
  for (int k = 0; k < kNumClasses; ++k) {
    Euro& e = euro_[static_cast<size_t>(k)];
    TrackedLabel& l = out->labels[static_cast<size_t>(k)];
    if (l.state == LabelState::kNone) {
      e.init = false;
      continue;
    }
    const double x = static_cast<double>(l.position.x), y = static_cast<double>(l.position.y);
    if (!e.init) {
      e = Euro{true, x, y, 0, 0};
      continue;
    }
    const double ad = alpha(o.d_cutoff_hz);
    e.dx += ad * ((x - e.x) / dt - e.dx);
    e.dy += ad * ((y - e.y) / dt - e.dy);
    const double a = alpha(o.min_cutoff_hz + o.beta * std::hypot(e.dx, e.dy));
    e.x += a * (x - e.x);
    e.y += a * (y - e.y);
    l.position = ImagePoint{static_cast<float>(e.x), static_cast<float>(e.y)};
  }
}

void BayesTracker::Step(const BayesObservation& obs, TrackedFrame* out) {
  *out = TrackedFrame{};
  out->frame = obs.frame;
  maps_ = obs.has_silhouette ? BuildPriorMaps(obs.measures, options_.profile) : PriorMaps{};
  if (maps_.valid) {
    Classify(obs, out);
    if (options_.swap_repair) RepairSwaps(out);
  } else {
    out->noise = static_cast<int>(obs.candidates.size());
  }
  head_lost_ = out->present(kHead) ? 0 : head_lost_ + 1;
  FillGaps(out);
  previous_ = *out;
  has_previous_ = true;
  if (options_.smoothing.enabled) Smooth(out);
}

void AppendTrackRows(const TrackedFrame& frame, std::string* out) {
  char line[160];
  for (int k = 0; k < kNumClasses; ++k) {
    const TrackedLabel& l = frame.labels[static_cast<size_t>(k)];
    if (l.state == LabelState::kNone) continue;
    std::snprintf(line, sizeof line, "%d,%s,%.2f,%.2f,%.3f,%s\n", frame.frame, kExtremityNames[static_cast<size_t>(k)].data(),
                  static_cast<double>(l.position.x), static_cast<double>(l.position.y), static_cast<double>(l.intensity),
                  LabelStateName(l.state).data());
    *out += line;
  }
}

}  // namespace geomocap::label
