#include "geomocap/eval/oracle.h"

#include <cassert>
#include <cmath>
#include <limits>

namespace geomocap::eval {
namespace {

// Costs: a candidate's distance to the tip (pixels, < the image diagonal); leaving a label
// unplaced costs more than any set of distances, and an impossible pair more than that.
constexpr double kUnplaced = 1e6;
constexpr double kImpossible = 1e9;

}  // namespace

std::vector<int> MinCostAssignment(const std::vector<double>& cost, int rows, int columns) {
  assert(rows >= 0 && rows <= columns && cost.size() == static_cast<size_t>(rows) * static_cast<size_t>(columns));
  // Potentials u (rows), v (columns), 1-based with column 0 a virtual start; p[j] = row of column j.
  const double inf = std::numeric_limits<double>::infinity();
  const auto n = static_cast<size_t>(rows), m = static_cast<size_t>(columns);
  std::vector<double> u(n + 1, 0), v(m + 1, 0), minv(m + 1);
  std::vector<size_t> p(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (size_t i = 1; i <= n; ++i) {
    p[0] = i;
    size_t j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const size_t i0 = p[j0];
      double delta = inf;
      size_t j1 = 0;
      for (size_t j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = cost[(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (size_t j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> column(n, -1);
  for (size_t j = 1; j <= m; ++j) {
    if (p[j] != 0) column[p[j] - 1] = static_cast<int>(j - 1);
  }
  return column;
}

TrackFrame OracleFrame(const TruthFrame& truth, const RegionMask& regions, const FrameCandidates* candidates,
                       const EvalOptions& options) {
  TrackFrame out;
  out.frame = truth.frame;
  if (candidates == nullptr || candidates->candidates.empty()) return out;
  const std::vector<Candidate>& list = candidates->candidates;
  std::vector<int> labels;
  for (int k = 0; k < kNumLabels; ++k) {
    if (truth.visible[static_cast<size_t>(k)] && options.scored[static_cast<size_t>(k)]) labels.push_back(k);
  }
  if (labels.empty()) return out;
  // Rows: the visible labels; columns: the candidates, then one "unplaced" column per label.
  const int rows = static_cast<int>(labels.size());
  const int columns = static_cast<int>(list.size()) + rows;
  std::vector<double> cost(static_cast<size_t>(rows) * static_cast<size_t>(columns), kImpossible);
  for (int r = 0; r < rows; ++r) {
    const int k = labels[static_cast<size_t>(r)];
    const ImagePoint tip = truth.tips[static_cast<size_t>(k)];
    double* row = &cost[static_cast<size_t>(r) * static_cast<size_t>(columns)];
    for (size_t c = 0; c < list.size(); ++c) {
      const ImagePoint q = list[c].position;
      if (InsideRegion(regions, k, q, options.tolerance_px)) {
        row[c] = std::hypot(static_cast<double>(q.x) - static_cast<double>(tip.x), static_cast<double>(q.y) - static_cast<double>(tip.y));
      }
    }
    row[list.size() + static_cast<size_t>(r)] = kUnplaced;
  }
  const std::vector<int> chosen = MinCostAssignment(cost, rows, columns);
  for (int r = 0; r < rows; ++r) {
    const int c = chosen[static_cast<size_t>(r)];
    if (c < 0 || c >= static_cast<int>(list.size())) continue;
    if (cost[static_cast<size_t>(r) * static_cast<size_t>(columns) + static_cast<size_t>(c)] >= kUnplaced) continue;
    const auto k = static_cast<size_t>(labels[static_cast<size_t>(r)]);
    out.present[k] = true;
    out.position[k] = list[static_cast<size_t>(c)].position;
  }
  return out;
}

StatusOr<Track> OracleTrack(const std::vector<TruthFrame>& truth, const std::vector<RegionMask>& regions,
                            const std::vector<FrameCandidates>& candidates, const EvalOptions& options,
                            const std::string& source) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError(why);
  const std::string prefix = source.empty() ? "" : source + ": ";
  if (regions.size() != truth.size()) {
    return InvalidArgumentError(prefix + std::to_string(regions.size()) + " region masks for " +
                                std::to_string(truth.size()) + " truth frames");
  }
  for (size_t i = 0; i < regions.size(); ++i) {
    if (!regions[i].Validate()) return InvalidArgumentError(prefix + "region mask " + std::to_string(i) + ": bad size");
  }
  Track track;
  track.source = source;
  size_t t = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const int frame = candidates[i].frame;
    if (i > 0 && frame <= candidates[i - 1].frame) {
      return InvalidArgumentError(prefix + "candidate frames must be strictly increasing (frame " + std::to_string(frame) +
                                  " follows " + std::to_string(candidates[i - 1].frame) + ")");
    }
    while (t < truth.size() && truth[t].frame < frame) ++t;
    if (t == truth.size() || truth[t].frame != frame) {
      return DataError(prefix + "candidate frame " + std::to_string(frame) + " is not in the ground truth (" +
                       std::to_string(truth.size()) + " frames)");
    }
    const TrackFrame f = OracleFrame(truth[t], regions[t], &candidates[i], options);
    bool any = false;
    for (bool p : f.present) any |= p;
    if (any) track.frames.push_back(f);
  }
  return track;
}

}  // namespace geomocap::eval
