#include "geomocap/fusion/two_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace geomocap::fusion {
namespace {

struct Normalised {
  int label;
  double u, v;  // (x - centre) / height, (bottom - y) / height
  ImagePoint pixel;
};

std::vector<Normalised> Normalise(const ViewFrame& view) {
  std::vector<Normalised> out;
  const double h = NormalisingHeight(view);
  if (!view.has_silhouette || !(h > 0)) return out;
  for (const ViewPoint& p : view.points) {
    if (p.label < 0 || p.label >= kNumLabels || !std::isfinite(p.position.x) || !std::isfinite(p.position.y)) continue;
    const double x = p.position.x, y = p.position.y, centre = view.centre_x, bottom = view.bottom_y;
    out.push_back({p.label, (x - centre) / h, (bottom - y) / h, p.position});
  }
  return out;
}

// The middle of `view`'s silhouette section at normalised height v, normalised like x; 0 (the
// silhouette centre) without sections or outside them.
double SectionMiddle(const ViewFrame& view, double v) {
  const double h = NormalisingHeight(view);
  if (view.sections.empty() || !(h > 0)) return 0;
  const double row = static_cast<double>(view.bottom_y) - v * h;
  const long i = std::lround(row - static_cast<double>(view.top_y));
  if (i < 0 || i >= static_cast<long>(view.sections.size())) return 0;
  const std::array<float, 2>& s = view.sections[static_cast<size_t>(i)];
  if (!(s[1] >= s[0])) return 0;
  const double left = s[0], right = s[1], centre = view.centre_x;
  return ((left + right) / 2 - centre) / h;
}

// World axes from the views: X = front u, Z = -side u (the side camera's right is -Z).
Eigen::Vector3d World(double front_u, double side_u, double v) { return {front_u, v, -side_u}; }

}  // namespace

std::vector<Point3d> FuseViews(const ViewFrame& front, const ViewFrame& side, const FusionOptions& options) {
  const std::vector<Normalised> f = Normalise(front), s = Normalise(side);
  std::vector<bool> used_f(f.size(), false), used_s(s.size(), false);
  std::vector<Point3d> out;
  auto has = [&](int label) { return std::any_of(out.begin(), out.end(), [&](const Point3d& p) { return p.label == label; }); };
  // 1. The same label at the same height in both views.
  for (size_t i = 0; i < f.size(); ++i) {
    for (size_t j = 0; j < s.size(); ++j) {
      if (used_f[i] || used_s[j] || f[i].label != s[j].label || std::abs(f[i].v - s[j].v) > options.y_tolerance) continue;
      if (has(f[i].label)) continue;
      used_f[i] = used_s[j] = true;
      out.push_back({f[i].label, World(f[i].u, s[j].u, (f[i].v + s[j].v) / 2), Source::kBothViews, false, {f[i].pixel, s[j].pixel}});
    }
  }
  // 2. Different labels at the same height: one point, the more reliable view's label
  // (thesis Fig. 4.3); nearest heights first.
  struct Pair {
    size_t i, j;
    double dv;
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < f.size(); ++i) {
    for (size_t j = 0; j < s.size(); ++j) {
      const double dv = std::abs(f[i].v - s[j].v);
      if (!used_f[i] && !used_s[j] && dv <= options.y_tolerance) pairs.push_back({i, j, dv});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.dv < b.dv; });
  for (const Pair& p : pairs) {
    if (used_f[p.i] || used_s[p.j]) continue;
    const bool front_wins = front.reliability >= side.reliability;
    const int label = front_wins ? f[p.i].label : s[p.j].label;
    if (has(label)) continue;
    used_f[p.i] = used_s[p.j] = true;
    out.push_back({label, World(f[p.i].u, s[p.j].u, (f[p.i].v + s[p.j].v) / 2), Source::kBothViews, true, {f[p.i].pixel, s[p.j].pixel}});
  }
  // 3. Seen in one view only: the missing coordinate from the other view's section.
  for (size_t i = 0; i < f.size(); ++i) {
    if (used_f[i] || has(f[i].label)) continue;
    out.push_back({f[i].label, World(f[i].u, SectionMiddle(side, f[i].v), f[i].v), Source::kFrontOnly, false, {f[i].pixel, std::nullopt}});
  }
  for (size_t j = 0; j < s.size(); ++j) {
    if (used_s[j] || has(s[j].label)) continue;
    out.push_back({s[j].label, World(SectionMiddle(front, s[j].v), s[j].u, s[j].v), Source::kSideOnly, false, {std::nullopt, s[j].pixel}});
  }
  return out;
}

double NormalisingHeight(const ViewFrame& view) {
  return view.height_px > 0 ? static_cast<double>(view.height_px) : static_cast<double>(view.bottom_y) - static_cast<double>(view.top_y);
}

std::optional<Eigen::Vector3d> FuseCentre(const ViewFrame& front, const ViewFrame& side) {
  auto height = [](const ViewFrame& v) -> std::optional<double> {
    const double h = NormalisingHeight(v);
    if (!v.has_silhouette || !(h > 0)) return std::nullopt;
    return (static_cast<double>(v.bottom_y) - static_cast<double>(v.centre_y)) / h;
  };
  const std::optional<double> f = height(front), s = height(side);
  if (!f) return std::nullopt;
  return Eigen::Vector3d(0, s ? (*f + *s) / 2 : *f, 0);
}

bool IsKeyFrame(const ViewFrame& front, const ViewFrame& side, const std::vector<Point3d>& fused) {
  if (front.reliability < 10 || side.reliability < 10 || fused.size() != static_cast<size_t>(kNumLabels)) return false;
  return std::all_of(fused.begin(), fused.end(), [](const Point3d& p) { return p.source == Source::kBothViews && !p.relabelled; });
}

void Tracker3d::Step(const std::vector<Point3d>& fused, bool key_frame, TrackedFrame3d* out) {
  *out = TrackedFrame3d{};
  out->key_frame = key_frame;
  const size_t n = std::min(fused.size(), static_cast<size_t>(kNumLabels));
  std::array<int, kNumLabels> assigned;  // per candidate: its label, or -1
  assigned.fill(-1);
  if (key_frame) {
    for (size_t c = 0; c < n; ++c) assigned[c] = fused[c].label;
  } else {
    // The optimal assignment of candidates to labels: a candidate goes to a label whose last
    // position lies within max_jump (cost: the distance), to its own label when that label has
    // no recent position (cost: just under max_jump), or stays out (cost: max_jump). Five
    // labels at most: exhaustive search is exact and costs microseconds.
    auto cost = [&](size_t c, int label) -> double {
      const auto& last = last_[static_cast<size_t>(label)];
      const bool alive = last.has_value() && age_[static_cast<size_t>(label)] <= options_.hold_frames;
      if (alive) {
        const double d = (fused[c].position - *last).norm();
        return d <= options_.max_jump ? d : std::numeric_limits<double>::infinity();
      }
      return fused[c].label == label ? 0.999 * options_.max_jump : std::numeric_limits<double>::infinity();
    };
    std::array<int, kNumLabels> current;
    current.fill(-1);
    double best = std::numeric_limits<double>::infinity();
    std::array<bool, kNumLabels> taken{};
    auto search = [&](auto&& self, size_t c, double so_far) -> void {
      if (so_far >= best) return;
      if (c >= n) {  // ">=": GCC 12 then sees c < n <= kNumLabels below (no -Warray-bounds false positive)
        best = so_far, assigned = current;
        return;
      }
      current[c] = -1;
      self(self, c + 1, so_far + options_.max_jump);
      for (int l = 0; l < kNumLabels; ++l) {
        if (taken[static_cast<size_t>(l)]) continue;
        const double k = cost(c, l);
        if (!std::isfinite(k)) continue;
        taken[static_cast<size_t>(l)] = true;
        current[c] = l;
        self(self, c + 1, so_far + k);
        taken[static_cast<size_t>(l)] = false;
      }
      current[c] = -1;
    };
    search(search, 0, 0.0);
  }
  std::array<bool, kNumLabels> seen{};
  for (size_t c = 0; c < n; ++c) {
    const int l = assigned[c];
    if (l < 0) continue;
    Point3d p = fused[c];
    p.relabelled = p.relabelled || p.label != l;
    p.label = l;
    out->points[static_cast<size_t>(l)] = p;
    seen[static_cast<size_t>(l)] = true;
  }
  for (int l = 0; l < kNumLabels; ++l) {
    const size_t k = static_cast<size_t>(l);
    if (seen[k]) {
      last_[k] = out->points[k]->position;
      age_[k] = 0;
      continue;
    }
    // Lost in both views (or rejected as a jump): the last position for hold_frames.
    if (last_[k] && ++age_[k] <= options_.hold_frames) {
      Point3d held;
      held.label = l;
      held.position = *last_[k];
      held.source = Source::kHeld;
      out->points[k] = held;
    }
  }
}

}  // namespace geomocap::fusion
