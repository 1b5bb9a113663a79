#include "geomocap/exporters/key_reduction.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace geomocap::exporters {
namespace {

// Ramer-Douglas-Peucker over frame indices, iterative (a 10,000-frame clip must not recurse
// 10,000 deep). error(a, b, k): the miss at frame k of the interpolation between keys a and b.
template <typename Error>
std::vector<int> Reduce(int n, double tolerance, Error error) {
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
    for (int k = a + 1; k < b; ++k) {
      const double e = error(a, b, k);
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
  return Reduce(static_cast<int>(values.size()), tolerance, [&](int a, int b, int k) {
    const double t = static_cast<double>(k - a) / (b - a);
    const Eigen::Vector3d v = (1 - t) * values[static_cast<size_t>(a)] + t * values[static_cast<size_t>(b)];
    return (v - values[static_cast<size_t>(k)]).norm();
  });
}

std::vector<int> ReduceRotationKeys(std::span<const Eigen::Quaterniond> values, double tolerance_rad) {
  return Reduce(static_cast<int>(values.size()), tolerance_rad, [&](int a, int b, int k) {
    const double t = static_cast<double>(k - a) / (b - a);
    const Eigen::Quaterniond& qa = values[static_cast<size_t>(a)];
    Eigen::Quaterniond qb = values[static_cast<size_t>(b)];
    if (qa.dot(qb) < 0) qb.coeffs() = -qb.coeffs();
    const Eigen::Quaterniond q = qa.slerp(t, qb);
    const double d = std::min(1.0, std::abs(q.dot(values[static_cast<size_t>(k)])));
    return 2 * std::acos(d);
  });
}

}  // namespace geomocap::exporters
