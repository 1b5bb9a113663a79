#include "geomocap/exporters/key_reduction.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace geomocap::exporters {
namespace {

// Ramer-Douglas-Peucker over frame indices, iterative (a 10,000-frame clip must not recurse
// 10,000 deep). segment(a, b) returns the miss function of the interpolation between keys a
// and b: miss(k) at frame k, any measure increasing with the error, compared with `tolerance`
// in the same measure.
template <typename Segment>
std::vector<int> Reduce(int n, double tolerance, Segment segment) {
  std::vector<int> keep;
  if (n <= 0) return keep;
  if (n <= 2 || tolerance <= 0) {
    keep.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) keep[static_cast<size_t>(i)] = i;
    return keep;
  }
  std::vector<char> kept(static_cast<size_t>(n), 0);
  kept.front() = kept.back() = 1;
  std::vector<std::pair<int, int>> stack = {{0, n - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1;
    int at = -1;
    const auto miss = segment(a, b);
    for (int k = a + 1; k < b; ++k) {
      const double e = miss(k);
      if (e > worst) {
        worst = e;
        at = k;
      }
    }
    if (at >= 0 && worst > tolerance) {
      kept[static_cast<size_t>(at)] = 1;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    }
  }
  for (int i = 0; i < n; ++i) {
    if (kept[static_cast<size_t>(i)]) keep.push_back(i);
  }
  return keep;
}

}  // namespace

std::vector<int> ReduceVectorKeys(std::span<const Eigen::Vector3d> values, double tolerance) {
  return Reduce(static_cast<int>(values.size()), tolerance * tolerance, [&](int a, int b) {
    const Eigen::Vector3d va = values[static_cast<size_t>(a)], step = (values[static_cast<size_t>(b)] - va) / (b - a);
    return [&values, va, step, a](int k) { return (va + (k - a) * step - values[static_cast<size_t>(k)]).squaredNorm(); };
  });
}

std::vector<int> ReduceRotationKeys(std::span<const Eigen::Quaterniond> values, double tolerance_rad) {
  // The miss as 1 - |cos(angle / 2)| between the slerped and the true rotation: no acos per
  // frame, and the same order as the angle.
  const double tolerance = tolerance_rad <= 0 ? 0 : 1 - std::cos(std::min(tolerance_rad, std::numbers::pi) / 2);
  return Reduce(static_cast<int>(values.size()), tolerance, [&](int a, int b) {
    const Eigen::Vector4d qa = values[static_cast<size_t>(a)].coeffs();
    Eigen::Vector4d qb = values[static_cast<size_t>(b)].coeffs();
    if (qa.dot(qb) < 0) qb = -qb;  // the shortest arc
    const double theta = std::acos(std::min(1.0, qa.dot(qb)));
    const double sin_theta = std::sin(theta);
    const int span = b - a;
    return [&values, qa, qb, theta, sin_theta, span, a](int k) {
      const double t = static_cast<double>(k - a) / span;
      // Nearly equal ends: linear interpolation is slerp to well below any tolerance.
      const Eigen::Vector4d q = sin_theta < 1e-9 ? Eigen::Vector4d((1 - t) * qa + t * qb)
                                                 : Eigen::Vector4d((std::sin((1 - t) * theta) * qa + std::sin(t * theta) * qb) / sin_theta);
      return 1 - std::min(1.0, std::abs(q.normalized().dot(values[static_cast<size_t>(k)].coeffs())));
    };
  });
}

}  // namespace geomocap::exporters
