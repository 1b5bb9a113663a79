// The one percentile every table, check and report uses (the evaluations, the clip checks, the
// retargeting scores, the capture's clean-up and report): one rank rule, so that a median means
// the same everywhere.
#pragma once

#include <algorithm>
#include <vector>

namespace geomocap {

// The value at rank round(q (n - 1)) of `v` in ascending order (q in [0, 1]); 0 when empty.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace geomocap
