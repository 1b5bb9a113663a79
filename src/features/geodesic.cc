#include "geomocap/features/geodesic.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

namespace geomocap::features {
namespace {

constexpr int32_t kBlocked = -1;
constexpr int32_t kUnset = std::numeric_limits<int32_t>::max();

size_t Idx(int i) { return static_cast<size_t>(i); }

// Dial's algorithm: a circular array of buckets indexed by distance modulo (max step + 1).
// Every step cost is a small positive integer, so each pixel is settled once and the total work
// is O(N + max distance).
void DialOnGrid(int width, int seed_index, int straight, int diagonal,
                std::vector<int32_t>& cost, std::vector<std::vector<int32_t>>& buckets) {
  const int n_buckets = std::max(straight, diagonal) + 1;
  if (static_cast<int>(buckets.size()) < n_buckets) buckets.resize(Idx(n_buckets));
  for (auto& b : buckets) b.clear();
  const int offsets[8] = {1, -1, width, -width, width + 1, width - 1, -width + 1, -width - 1};
  const int32_t weights[8] = {straight, straight, straight, straight, diagonal, diagonal, diagonal, diagonal};
  cost[Idx(seed_index)] = 0;
  buckets[0].push_back(seed_index);
  long pending = 1;
  for (int32_t d = 0; pending > 0; ++d) {
    auto& bucket = buckets[Idx(d % n_buckets)];
    // Relaxations from this bucket land in other buckets (weights >= 1), so iterating by
    // index while the vector is stable is safe.
    for (size_t k = 0; k < bucket.size(); ++k) {
      const int32_t i = bucket[k];
      --pending;
      if (cost[Idx(i)] != d) continue;  // stale entry: settled earlier with a smaller cost
      for (int j = 0; j < 8; ++j) {
        const int32_t next = i + offsets[j];
        const int32_t nd = d + weights[j];
        // Blocked pixels hold -1 and never compare greater.
        if (cost[Idx(next)] > nd) {
          cost[Idx(next)] = nd;
          buckets[Idx(nd % n_buckets)].push_back(next);
          ++pending;
        }
      }
    }
    bucket.clear();
  }
}

void BuildElement(StructuringElement shape, int size, cv::Mat* element) {
  const int r = (size - 1) / 2;
  element->create(size, size, CV_8UC1);
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int l1 = std::abs(dx) + std::abs(dy);
      bool in = true;
      if (shape == StructuringElement::kCross) in = l1 <= r;
      if (shape == StructuringElement::kOctagon) in = l1 <= r + (r + 1) / 2;
      element->at<uint8_t>(dy + r, dx + r) = in ? 1 : 0;
    }
  }
}

// A plain fill: cv::Mat::setTo(Scalar) allocates a temporary on every call.
void FillUnreachable(cv::Size size, cv::Mat* distance) {
  distance->create(size, CV_32FC1);
  for (int y = 0; y < size.height; ++y) {
    float* row = distance->ptr<float>(y);
    std::fill(row, row + size.width, kUnreachable);
  }
}

void ExactMap(const RunSilhouette& s, cv::Point seed, GridMetric metric, GeodesicContext* ctx,
              cv::Mat* distance) {
  const cv::Rect box = s.bounding_box;
  // One blocked pixel of border on every side: neighbour offsets need no bounds checks.
  const int w = box.width + 2;
  const int h = box.height + 2;
  ctx->cost.assign(Idx(w * h), kBlocked);
  for (const Run& r : s.runs) {
    int32_t* row = ctx->cost.data() + (r.y - box.y + 1) * w + 1 - box.x;
    std::fill(row + r.x0, row + r.x1 + 1, kUnset);
  }
  int straight = 1, diagonal = 2;
  float scale = 1.f;
  if (metric == GridMetric::k8) diagonal = 1;
  if (metric == GridMetric::kChamfer34) {
    straight = 3;
    diagonal = 4;
    scale = 1.f / 3.f;
  }
  const int seed_index = (seed.y - box.y + 1) * w + (seed.x - box.x + 1);
  DialOnGrid(w, seed_index, straight, diagonal, ctx->cost, ctx->buckets);

  FillUnreachable(s.image_size, distance);
  for (const Run& r : s.runs) {
    const int32_t* row = ctx->cost.data() + (r.y - box.y + 1) * w + 1 - box.x;
    float* out = distance->ptr<float>(r.y);
    for (int x = r.x0; x <= r.x1; ++x) {
      // Every pixel of the 8-connected component is reachable with these step sets.
      out[x] = static_cast<float>(row[x]) * scale;
    }
  }
}

void MorphologicalMap(const RunSilhouette& s, cv::Point seed, const GeodesicOptions& options,
                      GeodesicContext* ctx, cv::Mat* distance) {
  const int r = (options.element_size - 1) / 2;
  BuildElement(options.element, options.element_size, &ctx->element);
  const cv::Rect box = s.bounding_box;
  ctx->domain.create(box.size(), CV_8UC1);
  ctx->domain.setTo(0);
  for (const Run& run : s.runs) {
    uint8_t* row = ctx->domain.ptr<uint8_t>(run.y - box.y);
    std::fill(row + (run.x0 - box.x), row + (run.x1 - box.x) + 1, uint8_t{255});
  }
  ctx->reached.create(box.size(), CV_8UC1);
  ctx->reached.setTo(0);
  ctx->reached.at<uint8_t>(seed.y - box.y, seed.x - box.x) = 255;

  FillUnreachable(s.image_size, distance);
  distance->at<float>(seed) = 0.f;
  cv::Mat dist_roi = (*distance)(box);
  int n = 0;
  // Eq 2.5: a pixel's distance is the first n at which the n-th geodesic dilation of the seed
  // within the silhouette contains it. Stop at idempotence.
  for (;;) {
    cv::dilate(ctx->reached, ctx->grown, ctx->element, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
               cv::Scalar(0));
    cv::bitwise_and(ctx->grown, ctx->domain, ctx->grown);
    ++n;
    const float value = static_cast<float>(n * r);
    bool changed = false;
    for (int y = 0; y < box.height; ++y) {
      const uint8_t* g = ctx->grown.ptr<uint8_t>(y);
      const uint8_t* old = ctx->reached.ptr<uint8_t>(y);
      float* d = dist_roi.ptr<float>(y);
      for (int x = 0; x < box.width; ++x) {
        if (g[x] != 0 && old[x] == 0) {
          d[x] = value;
          changed = true;
        }
      }
    }
    if (!changed) break;
    std::swap(ctx->reached, ctx->grown);
  }
  ctx->morphological_iterations = n - 1;
}

// Calls link(i, j) for every pair of 8-connected runs i in row y, j in row y + 1. One merge-like
// sweep per pair of rows: runs of a row are sorted and disjoint, so advancing the run that ends
// first never skips a pair. O(R) for the whole silhouette.
template <typename Link>
void ForEachAdjacentRunPair(const RunSilhouette& s, Link&& link) {
  for (int y = s.top; y < s.bottom; ++y) {
    int a = 0, a_end = 0, b = 0, b_end = 0;
    s.RowRange(y, &a, &a_end);
    s.RowRange(y + 1, &b, &b_end);
    while (a < a_end && b < b_end) {
      const Run& ra = s.runs[Idx(a)];
      const Run& rb = s.runs[Idx(b)];
      if (ra.x0 - 1 <= rb.x1 && rb.x0 <= ra.x1 + 1) link(a, b);
      // Ties advance the upper run: its 1-pixel-widened reach may still touch the next lower run.
      if (ra.x1 + 1 <= rb.x1) {
        ++a;
      } else {
        ++b;
      }
    }
  }
}

// Compressed adjacency lists of the run graph (both directions).
void BuildRunAdjacency(const RunSilhouette& s, std::vector<int32_t>* begin, std::vector<int32_t>* edges) {
  const size_t n = s.runs.size();
  begin->assign(n + 1, 0);
  ForEachAdjacentRunPair(s, [&](int a, int b) {
    ++(*begin)[Idx(a) + 1];
    ++(*begin)[Idx(b) + 1];
  });
  for (size_t i = 0; i < n; ++i) (*begin)[i + 1] += (*begin)[i];
  edges->resize(static_cast<size_t>((*begin)[n]));
  // Fill using the begin offsets as write cursors, then shift them back.
  ForEachAdjacentRunPair(s, [&](int a, int b) {
    (*edges)[static_cast<size_t>((*begin)[Idx(a)]++)] = b;
    (*edges)[static_cast<size_t>((*begin)[Idx(b)]++)] = a;
  });
  for (size_t i = n; i > 0; --i) (*begin)[i] = (*begin)[i - 1];
  (*begin)[0] = 0;
}

}  // namespace

bool GeodesicOptions::IsValid(std::string* error) const {
  if (method == GeodesicMethod::kMorphological && (element_size < 3 || element_size % 2 == 0)) {
    if (error) *error = "structuring element size must be odd and at least 3, got " + std::to_string(element_size);
    return false;
  }
  return true;
}

CentreOfGravity ComputeCentreOfGravity(const RunSilhouette& s) {
  assert(!s.empty());
  // Integer sums are exact; a 1280x720 full mask sums to ~6e8 per axis, far inside int64.
  int64_t sum_x = 0;
  int64_t sum_y = 0;
  for (const Run& r : s.runs) {
    const int64_t len = r.length();
    sum_x += (static_cast<int64_t>(r.x0) + r.x1) * len / 2;
    sum_y += static_cast<int64_t>(r.y) * len;
  }
  CentreOfGravity cog;
  const double area = static_cast<double>(s.area);
  const double cx = static_cast<double>(sum_x) / area;
  const double cy = static_cast<double>(sum_y) / area;
  cog.centroid = cv::Point2f(static_cast<float>(cx), static_cast<float>(cy));
  cog.seed = cv::Point(static_cast<int>(std::lround(cx)), static_cast<int>(std::lround(cy)));
  if (s.Contains(cog.seed.x, cog.seed.y)) return cog;

  // Thesis 2.3.1: pull the reference point to the closest inner pixel (Euclidean).
  cog.pulled_inside = true;
  double best = std::numeric_limits<double>::infinity();
  const long rx = std::lround(cx);
  for (const Run& r : s.runs) {
    const long x = std::clamp(rx, static_cast<long>(r.x0), static_cast<long>(r.x1));
    const double dx = static_cast<double>(x) - cx;
    const double dy = static_cast<double>(r.y) - cy;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best) {
      best = d2;
      cog.seed = cv::Point(static_cast<int>(x), r.y);
    }
  }
  return cog;
}

float SliceDistances::At(int x, int y) const {
  const int r = silhouette->FindRun(x, y);
  if (r < 0) return kUnreachable;
  const int32_t key = (*key_x)[Idx(r)];
  if (key < 0) return kUnreachable;
  return static_cast<float>((*key_distance)[Idx(r)] + std::abs(x - key));
}

SliceDistances ComputeSliceDistances(const RunSilhouette& s, cv::Point seed, GeodesicContext* ctx) {
  const size_t n = s.runs.size();
  ctx->run_key_x.assign(n, -1);
  ctx->run_key_distance.assign(n, kUnset);
  SliceDistances result{&s, &ctx->run_key_x, &ctx->run_key_distance};
  const int seed_run = s.FindRun(seed.x, seed.y);
  assert(seed_run >= 0);
  if (seed_run < 0) return result;

  // Runs are visited in order of their key distance (Dijkstra with a bucket queue, the
  // thesis's breadth-first pass made exact on the run graph). A step into a neighbouring run
  // costs the block distance from the parent's key pixel to the nearest pixel of that run,
  // which is at most the image width + 1, hence the bucket count.
  const int n_buckets = s.image_size.width + 2;
  auto& buckets = ctx->buckets;
  if (static_cast<int>(buckets.size()) < n_buckets) buckets.resize(Idx(n_buckets));
  for (int b = 0; b < n_buckets; ++b) buckets[Idx(b)].clear();
  std::vector<uint8_t>& settled = ctx->run_settled;
  settled.assign(n, 0);
  BuildRunAdjacency(s, &ctx->run_adjacency_begin, &ctx->run_adjacency);

  ctx->run_key_x[Idx(seed_run)] = seed.x;
  ctx->run_key_distance[Idx(seed_run)] = 0;
  buckets[0].push_back(seed_run);
  long pending = 1;
  for (int32_t d = 0; pending > 0; ++d) {
    auto& bucket = buckets[Idx(d % n_buckets)];
    for (size_t k = 0; k < bucket.size(); ++k) {
      const int32_t ri = bucket[k];
      --pending;
      if (settled[Idx(ri)] != 0 || ctx->run_key_distance[Idx(ri)] != d) continue;
      settled[Idx(ri)] = 1;
      const int32_t px = ctx->run_key_x[Idx(ri)];
      for (int32_t e = ctx->run_adjacency_begin[Idx(ri)]; e < ctx->run_adjacency_begin[Idx(ri) + 1]; ++e) {
        const int32_t ci = ctx->run_adjacency[Idx(e)];
        if (settled[Idx(ci)] != 0) continue;
        const Run& next = s.runs[Idx(ci)];
        const int32_t x = std::clamp(px, next.x0, next.x1);
        const int32_t nd = d + std::abs(x - px) + 1;
        if (nd < ctx->run_key_distance[Idx(ci)]) {
          ctx->run_key_distance[Idx(ci)] = nd;
          ctx->run_key_x[Idx(ci)] = x;
          buckets[Idx(nd % n_buckets)].push_back(ci);
          ++pending;
        }
      }
    }
    bucket.clear();
  }
  return result;
}

void ComputeGeodesicMap(const RunSilhouette& s, cv::Point seed, const GeodesicOptions& options,
                        GeodesicContext* context, cv::Mat* distance) {
  assert(!s.empty() && s.Contains(seed.x, seed.y));
  switch (options.method) {
    case GeodesicMethod::kExact:
      ExactMap(s, seed, options.metric, context, distance);
      return;
    case GeodesicMethod::kMorphological:
      MorphologicalMap(s, seed, options, context, distance);
      return;
    case GeodesicMethod::kSlices: {
      ComputeSliceDistances(s, seed, context);
      FillUnreachable(s.image_size, distance);
      for (size_t i = 0; i < s.runs.size(); ++i) {
        const Run& r = s.runs[i];
        float* out = distance->ptr<float>(r.y);
        const int32_t key = context->run_key_x[i];
        const int32_t kd = context->run_key_distance[i];
        for (int x = r.x0; x <= r.x1; ++x) out[x] = static_cast<float>(kd + std::abs(x - key));
      }
      return;
    }
  }
}

}  // namespace geomocap::features
