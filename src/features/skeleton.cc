#include "geomocap/features/skeleton.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace geomocap::features {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// The 8 neighbours in counter-clockwise order from east: E, NE, N, NW, W, SW, S, SE.
constexpr std::array<int, 8> kDx{1, 1, 0, -1, -1, -1, 0, 1};
constexpr std::array<int, 8> kDy{0, -1, -1, -1, 0, 1, 1, 1};

constexpr int Find(std::array<int, 8>& parent, int i) {
  while (parent[static_cast<size_t>(i)] != i) i = parent[static_cast<size_t>(i)];
  return i;
}

// Components among the neighbours whose bit in `code` equals `value`, with 8- or
// 4-adjacency between neighbour positions; with `touching_4` only components holding one of
// E, N, W, S (4-adjacent to the centre) count.
constexpr int NeighbourComponents(int code, int value, bool eight, bool touching_4) {
  std::array<int, 8> parent{0, 1, 2, 3, 4, 5, 6, 7};
  auto in = [&](int k) { return ((code >> k) & 1) == value; };
  for (int a = 0; a < 8; ++a) {
    for (int b = a + 1; b < 8; ++b) {
      if (!in(a) || !in(b)) continue;
      const int dx = kDx[static_cast<size_t>(a)] - kDx[static_cast<size_t>(b)];
      const int dy = kDy[static_cast<size_t>(a)] - kDy[static_cast<size_t>(b)];
      const int adx = dx < 0 ? -dx : dx, ady = dy < 0 ? -dy : dy;
      const bool adjacent = eight ? (adx <= 1 && ady <= 1) : (adx + ady == 1);
      if (adjacent) parent[static_cast<size_t>(Find(parent, a))] = Find(parent, b);
    }
  }
  int count = 0;
  for (int r = 0; r < 8; ++r) {
    if (!in(r) || Find(parent, r) != r) continue;
    bool touches = !touching_4;
    for (int k = 0; k < 8 && !touches; k += 2) touches = in(k) && Find(parent, k) == r;
    count += touches ? 1 : 0;
  }
  return count;
}

// Simple points for (8, 4) connectivity: one 8-component of foreground neighbours and one
// 4-component of background neighbours 4-adjacent to the centre (Rosenfeld). Computed at
// compile time: no global mutable state.
constexpr std::array<bool, 256> MakeSimpleTable() {
  std::array<bool, 256> t{};
  for (int c = 0; c < 256; ++c) {
    t[static_cast<size_t>(c)] = NeighbourComponents(c, 1, true, false) == 1 && NeighbourComponents(c, 0, false, true) == 1;
  }
  return t;
}
constexpr std::array<bool, 256> kSimple = MakeSimpleTable();

// Neighbour code of pixel `i` in a padded 0/1 buffer of row stride `s`.
inline int Code(const uint8_t* p, int32_t i, int32_t s) {
  const std::array<int32_t, 8> off{1, 1 - s, -s, -s - 1, -1, s - 1, s, s + 1};
  int code = 0;
  for (size_t k = 0; k < 8; ++k) code |= (p[i + off[k]] != 0 ? 1 : 0) << k;
  return code;
}

// Neighbour code of (x, y) in an unpadded CV_8UC1 image; outside counts as background.
int CodeAt(const cv::Mat& m, int x, int y) {
  int code = 0;
  for (size_t k = 0; k < 8; ++k) {
    const int nx = x + kDx[k], ny = y + kDy[k];
    if (nx >= 0 && ny >= 0 && nx < m.cols && ny < m.rows && m.at<uint8_t>(ny, nx) != 0) code |= 1 << k;
  }
  return code;
}

cv::Rect Grow(cv::Rect r, int by, cv::Size size) {
  return cv::Rect(r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by) & cv::Rect(0, 0, size.width, size.height);
}

constexpr float kInf = std::numeric_limits<float>::infinity();

// Mat::setTo allocates a scalar buffer on every call; rows of zeros do not.
void ZeroFill(cv::Mat* m) {
  for (int y = 0; y < m->rows; ++y) std::memset(m->ptr<uint8_t>(y), 0, static_cast<size_t>(m->cols) * m->elemSize());
}

// Dijkstra along skeleton pixels only: 1 per straight step, sqrt(2) per diagonal one.
// `distance` is image-sized (row-major, skeleton.cols wide) and +inf everywhere on entry;
// `touched` receives every pixel this run set, so that the caller can reset just those.
void SkeletonDijkstra(const cv::Mat& skeleton, cv::Point source, float* distance, std::vector<int32_t>* touched,
                      std::vector<std::pair<float, int32_t>>* heap) {
  const int w = skeleton.cols;
  heap->clear();
  touched->clear();
  const auto greater = [](const std::pair<float, int32_t>& a, const std::pair<float, int32_t>& b) { return a.first > b.first; };
  const int32_t s = source.y * w + source.x;
  distance[s] = 0;
  touched->push_back(s);
  heap->emplace_back(0.f, s);
  const float diag = std::sqrt(2.f);
  while (!heap->empty()) {
    std::pop_heap(heap->begin(), heap->end(), greater);
    const auto [d, i] = heap->back();
    heap->pop_back();
    if (d > distance[i]) continue;
    const int x = i % w, y = i / w;
    for (size_t k = 0; k < 8; ++k) {
      const int nx = x + kDx[k], ny = y + kDy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= skeleton.rows || !skeleton.at<uint8_t>(ny, nx)) continue;
      const float nd = d + ((k & 1) ? diag : 1.f);
      float& cur = distance[ny * w + nx];
      if (nd < cur) {
        if (cur == kInf) touched->push_back(ny * w + nx);
        cur = nd;
        heap->emplace_back(nd, ny * w + nx);
        std::push_heap(heap->begin(), heap->end(), greater);
      }
    }
  }
}

}  // namespace

void ThinHomotopic(const cv::Mat& mask, cv::Mat* skeleton, ThinningContext* ctx) {
  CV_Assert(mask.type() == CV_8UC1 && skeleton != nullptr && ctx != nullptr);
  const int w = mask.cols, h = mask.rows;
  const int32_t s = w + 2;
  const size_t total = static_cast<size_t>(s) * static_cast<size_t>(h + 2);
  ctx->padded.assign(total, 0);
  uint8_t* p = ctx->padded.data();
  for (int y = 0; y < h; ++y) {
    const uint8_t* src = mask.ptr<uint8_t>(y);
    uint8_t* dst = p + static_cast<size_t>(y + 1) * static_cast<size_t>(s) + 1;
    for (int x = 0; x < w; ++x) dst[x] = src[x] != 0 ? 1 : 0;
  }
  ctx->queued.assign(total, 0);
  ctx->border.clear();
  for (int y = 1; y <= h; ++y) {
    for (int x = 1; x <= w; ++x) {
      const int32_t i = y * s + x;
      if (p[i] && (!p[i - 1] || !p[i + 1] || !p[i - s] || !p[i + s])) {
        ctx->border.push_back(i);
        ctx->queued[static_cast<size_t>(i)] = 1;
      }
    }
  }
  // North, south, east, west: peeling one side at a time keeps the skeleton in the middle.
  const std::array<int32_t, 4> side{-s, s, 1, -1};
  bool removed = true;
  while (removed) {
    removed = false;
    ctx->next.clear();
    for (int32_t dir : side) {
      // Candidates are fixed at the start of the sub-pass: a pixel uncovered by a deletion in
      // this sub-pass waits for the next pass, or a two-pixel-wide limb would be eaten from
      // its end in one sweep.
      ctx->candidates.clear();
      for (int32_t i : ctx->border) {
        if (p[i] && !p[i + dir]) ctx->candidates.push_back(i);
      }
      for (int32_t i : ctx->candidates) {
        const int code = Code(p, i, s);
        if (!kSimple[static_cast<size_t>(code)] || std::popcount(static_cast<unsigned>(code)) <= 1) continue;
        p[i] = 0;
        removed = true;
        for (int32_t d : side) {
          const int32_t n = i + d;
          if (p[n] && !ctx->queued[static_cast<size_t>(n)]) {
            ctx->queued[static_cast<size_t>(n)] = 1;
            ctx->next.push_back(n);
          }
        }
      }
    }
    // Survivors stay on the border (they may become removable later); new border pixels join.
    size_t kept = 0;
    for (int32_t i : ctx->border) {
      if (p[i]) ctx->border[kept++] = i;
    }
    ctx->border.resize(kept);
    ctx->border.insert(ctx->border.end(), ctx->next.begin(), ctx->next.end());
  }
  skeleton->create(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const uint8_t* src = p + static_cast<size_t>(y + 1) * static_cast<size_t>(s) + 1;
    uint8_t* dst = skeleton->ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) dst[x] = src[x] ? 255 : 0;
  }
}

int EulerNumber8(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  // Gray's bit quads over the zero-padded image: E8 = (Q1 - Q3 - 2 QD) / 4. Each 2x2 quad is
  // coded a | b << 1 | c << 2 | d << 3 (a b above, c d below) and looked up.
  constexpr std::array<int, 16> kWeight = [] {
    std::array<int, 16> w{};
    for (int q = 0; q < 16; ++q) {
      const int n = std::popcount(static_cast<unsigned>(q));
      w[static_cast<size_t>(q)] = n == 1 ? 1 : n == 3 ? -1 : (q == 0b1001 || q == 0b0110) ? -2 : 0;
    }
    return w;
  }();
  long sum = 0;
  const int w = mask.cols;
  for (int y = -1; y < mask.rows; ++y) {
    const uint8_t* up = y >= 0 ? mask.ptr<uint8_t>(y) : nullptr;
    const uint8_t* down = y + 1 < mask.rows ? mask.ptr<uint8_t>(y + 1) : nullptr;
    // Sliding over x: the left column of the quad is the previous right column.
    int left = 0;
    for (int x = 0; x <= w; ++x) {
      const int b = x < w && up && up[x] ? 1 : 0;
      const int d = x < w && down && down[x] ? 1 : 0;
      const int right = b | d << 1;
      const int q = (left & 1) | (right & 1) << 1 | (left >> 1) << 2 | (right >> 1) << 3;
      sum += kWeight[static_cast<size_t>(q)];
      left = right;
    }
  }
  return static_cast<int>(sum / 4);
}

std::vector<cv::Point> SkeletonEndPoints(const cv::Mat& skeleton) {
  std::vector<cv::Point> ends;
  for (int y = 0; y < skeleton.rows; ++y) {
    for (int x = 0; x < skeleton.cols; ++x) {
      if (skeleton.at<uint8_t>(y, x) && std::popcount(static_cast<unsigned>(CodeAt(skeleton, x, y))) == 1) {
        ends.emplace_back(x, y);
      }
    }
  }
  return ends;
}

void PruneSelectively(std::span<const cv::Point> keep, cv::Mat* skeleton, std::vector<int32_t>* stack) {
  CV_Assert(skeleton != nullptr && skeleton->type() == CV_8UC1 && stack != nullptr);
  cv::Mat& m = *skeleton;
  const int w = m.cols;
  auto kept = [&](int x, int y) {
    return std::any_of(keep.begin(), keep.end(), [&](const cv::Point& k) { return k.x == x && k.y == y; });
  };
  // Removable: a branch end that is not a crucial point's pixel. An end is a simple pixel with at
  // most two neighbours (a lone neighbour, or two touching ones where a branch met a line at a
  // corner); removing simple pixels never cuts the skeleton nor opens a loop.
  auto removable = [&](int x, int y) {
    if (!m.at<uint8_t>(y, x)) return false;
    const int code = CodeAt(m, x, y);
    const int n = std::popcount(static_cast<unsigned>(code));
    return n >= 1 && n <= 2 && kSimple[static_cast<size_t>(code)] && !kept(x, y);
  };
  stack->clear();
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < w; ++x) {
      if (removable(x, y)) stack->push_back(y * w + x);
    }
  }
  while (!stack->empty()) {
    const int32_t i = stack->back();
    stack->pop_back();
    const int x = i % w, y = i / w;
    if (!removable(x, y)) continue;
    m.at<uint8_t>(y, x) = 0;
    for (size_t k = 0; k < 8; ++k) {
      const int nx = x + kDx[k], ny = y + kDy[k];
      if (nx >= 0 && ny >= 0 && nx < w && ny < m.rows && removable(nx, ny)) stack->push_back(ny * w + nx);
    }
  }
}

bool SkeletonOptions::IsValid(std::string* error) const {
  if (!(min_hole_fraction >= 0.f && min_hole_fraction < 1.f)) {
    if (error) *error = "min_hole_fraction must be in [0, 1)";
    return false;
  }
  return torso.IsValid(error);
}

SkeletonAnalyzer::SkeletonAnalyzer(const SkeletonOptions& options) : options_(options) {}

Status SkeletonAnalyzer::Validate() const {
  std::string why;
  if (!options_.IsValid(&why)) return InvalidArgumentError("skeleton options: " + why);
  return Status::Ok();
}

void SkeletonAnalyzer::FillSmallHoles(const Candidates& c, SkeletonResult* r) {
  // Background of the bounding box grown by one pixel, 4-connected: what the frame of the ROI
  // reaches is outside; every other component is a hole.
  const cv::Rect roi = Grow(c.silhouette.bounding_box, 1, c.image_size);
  const int w = roi.width, h = roi.height;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  labels_.assign(n, 0);
  cv::Mat m = r->silhouette(roi);
  auto bg = [&](int x, int y) { return m.at<uint8_t>(y, x) == 0; };
  auto flood = [&](int x0, int y0, int32_t label) -> long {
    long area = 0;
    queue_.clear();
    queue_.push_back(y0 * w + x0);
    labels_[static_cast<size_t>(y0 * w + x0)] = label;
    for (size_t q = 0; q < queue_.size(); ++q) {
      const int32_t i = queue_[q];
      const int x = i % w, y = i / w;
      ++area;
      const std::array<cv::Point, 4> nb{cv::Point(x + 1, y), cv::Point(x - 1, y), cv::Point(x, y + 1), cv::Point(x, y - 1)};
      for (const cv::Point& p : nb) {
        if (p.x < 0 || p.y < 0 || p.x >= w || p.y >= h) continue;
        const size_t j = static_cast<size_t>(p.y * w + p.x);
        if (labels_[j] == 0 && bg(p.x, p.y)) {
          labels_[j] = label;
          queue_.push_back(static_cast<int32_t>(j));
        }
      }
    }
    return area;
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool frame = x == 0 || y == 0 || x == w - 1 || y == h - 1;
      if (frame && bg(x, y) && labels_[static_cast<size_t>(y * w + x)] == 0) flood(x, y, 1);
    }
  }
  const double height = static_cast<double>(c.silhouette.bounding_box.height);
  const long min_area = static_cast<long>(static_cast<double>(options_.min_hole_fraction) * height * height);
  r->filled_holes = 0;
  int32_t next = 2;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!bg(x, y) || labels_[static_cast<size_t>(y * w + x)] != 0) continue;
      const long area = flood(x, y, next++);
      if (area >= min_area) continue;
      for (int32_t i : queue_) m.at<uint8_t>(i / w, i % w) = 255;
      ++r->filled_holes;
    }
  }
}

void SkeletonAnalyzer::Link(SkeletonResult* r) {
  // Breadth-first (8-connected) inside the silhouette from each crucial point to the first
  // skeleton pixel: the geodesically nearest one, never across the background.
  const int w = r->silhouette.cols, h = r->silhouette.rows;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (steps_.size() != n) steps_.assign(n, -1);
  r->anchors.assign(points_.size(), cv::Point(-1, -1));
  r->link_px.assign(points_.size(), kInf);
  for (size_t k = 0; k < points_.size(); ++k) {
    const cv::Point start = points_[k];
    if (start.x < 0 || start.y < 0 || start.x >= w || start.y >= h || !r->silhouette.at<uint8_t>(start)) continue;
    queue_.clear();
    queue_.push_back(start.y * w + start.x);
    steps_[static_cast<size_t>(queue_[0])] = 0;
    for (size_t q = 0; q < queue_.size(); ++q) {
      const int32_t i = queue_[q];
      const int x = i % w, y = i / w;
      if (r->pruned.at<uint8_t>(y, x)) {
        r->anchors[k] = cv::Point(x, y);
        r->link_px[k] = static_cast<float>(steps_[static_cast<size_t>(i)]);
        break;
      }
      for (size_t d = 0; d < 8; ++d) {
        const int nx = x + kDx[d], ny = y + kDy[d];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || !r->silhouette.at<uint8_t>(ny, nx)) continue;
        const size_t j = static_cast<size_t>(ny * w + nx);
        if (steps_[j] >= 0) continue;
        steps_[j] = steps_[static_cast<size_t>(i)] + 1;
        queue_.push_back(static_cast<int32_t>(j));
      }
    }
    for (int32_t i : queue_) steps_[static_cast<size_t>(i)] = -1;  // only what this search touched
  }
}

void SkeletonAnalyzer::Dijkstra(const cv::Mat& skeleton, cv::Point source, std::vector<float>* distance) {
  SkeletonDijkstra(skeleton, source, distance->data(), &queue_, &heap_);
}

void SkeletonAnalyzer::Run(const Candidates& c, int frame, SkeletonResult* r, IntraFeatures* out, int max_points) {
  const auto t0 = Clock::now();
  out->frame = frame;
  out->points.clear();
  out->geodesic.clear();
  out->from_cog.clear();
  out->loops = 0;
  out->torso_valid = false;
  out->torso_angle = 0;
  r->anchors.clear();
  r->link_px.clear();
  r->cog_projection = cv::Point(-1, -1);
  r->torso = TorsoAxis{};
  r->euler = 0;
  r->filled_holes = 0;
  r->timings = SkeletonTimings{};
  if (c.empty()) {
    out->centre_of_gravity = ImagePoint{};
    out->silhouette_height = 0;
    out->silhouette_bottom = 0;
    r->silhouette.create(c.image_size.height > 0 ? c.image_size : cv::Size(1, 1), CV_8UC1);
    ZeroFill(&r->silhouette);
    r->silhouette.copyTo(r->raw);
    r->silhouette.copyTo(r->pruned);
    return;
  }
  const cv::Rect box = c.silhouette.bounding_box;
  out->centre_of_gravity = ImagePoint{c.centre.centroid.x, c.centre.centroid.y};
  out->silhouette_height = static_cast<float>(box.height);
  out->silhouette_bottom = static_cast<float>(box.y + box.height - 1);

  // The crucial points; beyond max_points the strongest are kept (contour order otherwise).
  points_.clear();
  std::vector<Candidate>& pts = out->points;
  for (const CircularMaximum& m : c.maxima) {
    const cv::Point& p = c.contour[static_cast<size_t>(m.index)];
    pts.push_back(Candidate{ImagePoint{static_cast<float>(p.x), static_cast<float>(p.y)}, m.intensity, m.index});
  }
  if (max_points >= 0 && static_cast<int>(pts.size()) > max_points) {
    // Equal intensities fall back on contour order: deterministic, and std::sort (unlike
    // stable_sort) needs no buffer.
    std::sort(pts.begin(), pts.end(), [](const Candidate& a, const Candidate& b) {
      return a.intensity != b.intensity ? a.intensity > b.intensity : a.contour_index < b.contour_index;
    });
    pts.resize(static_cast<size_t>(max_points));
    std::sort(pts.begin(), pts.end(), [](const Candidate& a, const Candidate& b) { return a.contour_index < b.contour_index; });
  }
  for (const Candidate& p : pts) points_.emplace_back(static_cast<int>(p.position.x), static_cast<int>(p.position.y));

  Rasterize(c.silhouette, &r->silhouette);
  const cv::Rect roi = Grow(box, 1, c.image_size);
  // One component: Euler number 1 means no hole, and most frames have none, so the hole search
  // runs only when there is something to find.
  r->euler = EulerNumber8(r->silhouette(roi));
  if (r->euler < 1) {
    FillSmallHoles(c, r);
    r->euler = EulerNumber8(r->silhouette(roi));
  }
  r->raw.create(c.image_size, CV_8UC1);
  ZeroFill(&r->raw);
  cv::Mat raw_roi = r->raw(roi);
  ThinHomotopic(r->silhouette(roi), &raw_roi, &thinning_);
  const auto t1 = Clock::now();

  r->raw.copyTo(r->pruned);
  Link(r);
  // Anchors lie on the raw skeleton; pruning keeps them and removes every other branch end.
  keep_.clear();
  for (const cv::Point& a : r->anchors) {
    if (a.x >= 0) keep_.push_back(a - roi.tl());
  }
  cv::Mat pruned_roi = r->pruned(roi);
  PruneSelectively(keep_, &pruned_roi, &queue_);
  // One component: loops = 1 - Euler number (pruning and thinning keep it).
  out->loops = std::max(0, 1 - r->euler);
  const auto t2 = Clock::now();

  // CoG's horizontal projection: the pruned-skeleton pixel nearest to it on its row, or on the
  // nearest row that has one.
  const int cx = static_cast<int>(std::lround(c.centre.centroid.x));
  const int cy = static_cast<int>(std::lround(c.centre.centroid.y));
  for (int dy = 0; dy <= c.image_size.height && r->cog_projection.x < 0; ++dy) {
    for (int sign : {1, -1}) {
      const int y = cy + sign * dy;
      if (y < roi.y || y >= roi.y + roi.height) continue;
      int best = -1;
      for (int x = roi.x; x < roi.x + roi.width; ++x) {
        if (r->pruned.at<uint8_t>(y, x) && (best < 0 || std::abs(x - cx) < std::abs(best - cx))) best = x;
      }
      if (best >= 0) {
        r->cog_projection = cv::Point(best, y);
        break;
      }
      if (dy == 0) break;
    }
  }
  const size_t n = pts.size();
  out->geodesic.assign(n * n, kInf);
  out->from_cog.assign(n, kInf);
  const size_t pixels = static_cast<size_t>(c.image_size.area());
  if (map_.size() != pixels) map_.assign(pixels, kInf);
  const int w = c.image_size.width;
  auto reset = [&] {
    for (int32_t i : queue_) map_[static_cast<size_t>(i)] = kInf;
  };
  auto at = [&](cv::Point p) { return map_[static_cast<size_t>(p.y * w + p.x)]; };
  for (size_t i = 0; i < n; ++i) {
    out->geodesic[i * n + i] = 0;
    if (r->anchors[i].x < 0) continue;
    Dijkstra(r->pruned, r->anchors[i], &map_);
    for (size_t j = 0; j < n; ++j) {
      if (j == i || r->anchors[j].x < 0) continue;
      out->geodesic[i * n + j] = r->link_px[i] + at(r->anchors[j]) + r->link_px[j];
    }
    reset();
  }
  if (r->cog_projection.x >= 0) {
    Dijkstra(r->pruned, r->cog_projection, &map_);
    for (size_t j = 0; j < n; ++j) {
      if (r->anchors[j].x >= 0) out->from_cog[j] = at(r->anchors[j]) + r->link_px[j];
    }
    reset();
  }
  const auto t3 = Clock::now();

  r->torso = ComputeTorsoAxis(r->silhouette, box, static_cast<double>(box.height), options_.torso, &torso_);
  out->torso_valid = r->torso.valid;
  out->torso_angle = static_cast<float>(r->torso.angle_rad);
  const auto t4 = Clock::now();
  r->timings.thinning_ms = Ms(t0, t1);
  r->timings.pruning_ms = Ms(t1, t2);
  r->timings.maps_ms = Ms(t2, t3);
  r->timings.torso_ms = Ms(t3, t4);
  r->timings.total_ms = Ms(t0, t4);
}

cv::Mat DrawSkeletonPanel(const SkeletonResult& r, std::span<const DebugMark> marks, ImagePoint cog) {
  const cv::Size size = r.silhouette.size();
  cv::Mat left(size, CV_8UC3, cv::Scalar(40, 40, 40));
  left.setTo(cv::Scalar(110, 110, 110), r.silhouette);
  cv::Mat right = left.clone();
  left.setTo(cv::Scalar(0, 255, 255), r.raw);
  right.setTo(cv::Scalar(255, 255, 255), r.pruned);
  const cv::Point c(static_cast<int>(std::lround(cog.x)), static_cast<int>(std::lround(cog.y)));
  if (r.torso.valid) {
    const double len = size.height;
    const cv::Point2d d(std::cos(r.torso.angle_rad) * len, std::sin(r.torso.angle_rad) * len);
    cv::line(right, cv::Point2d(c) - d, cv::Point2d(c) + d, cv::Scalar(0, 165, 255), 1, cv::LINE_AA);
  }
  for (cv::Mat* half : {&left, &right}) {
    cv::drawMarker(*half, c, cv::Scalar(255, 0, 255), cv::MARKER_CROSS, 9, 1);
    for (const DebugMark& m : marks) {
      const cv::Point p(static_cast<int>(std::lround(m.position.x)), static_cast<int>(std::lround(m.position.y)));
      cv::circle(*half, p, 4, m.colour, cv::FILLED, cv::LINE_AA);
    }
  }
  if (r.cog_projection.x >= 0) cv::circle(right, r.cog_projection, 2, cv::Scalar(255, 0, 255), cv::FILLED);
  cv::Mat panel;
  cv::hconcat(left, right, panel);
  return panel;
}

cv::Mat DrawSkeletonMaps(const SkeletonResult& r, const IntraFeatures& features) {
  // One tile per source (each crucial point, then the CoG's projection), cropped to the
  // silhouette: the pruned skeleton coloured by geodesic distance from the source (blue near,
  // red far), the source ringed in white, every other point with its distance (Table 2.2).
  const cv::Size size = r.silhouette.size();
  cv::Rect box = size.area() > 0 ? cv::boundingRect(r.silhouette) : cv::Rect();
  if (box.empty()) return cv::Mat(cv::Size(64, 64), CV_8UC3, cv::Scalar(40, 40, 40));
  box = Grow(box, 24, size);
  std::vector<cv::Point> sources(r.anchors.begin(), r.anchors.end());
  sources.push_back(r.cog_projection);
  cv::Mat distance(size, CV_32FC1, cv::Scalar(kInf));
  std::vector<int32_t> touched;
  std::vector<std::pair<float, int32_t>> heap;
  std::vector<cv::Mat> tiles;
  const int n = static_cast<int>(features.points.size());
  for (size_t t = 0; t < sources.size(); ++t) {
    cv::Mat tile(size, CV_8UC3, cv::Scalar(40, 40, 40));
    tile.setTo(cv::Scalar(90, 90, 90), r.silhouette);
    const cv::Point source = sources[t];
    const bool is_cog = t + 1 == sources.size();
    if (source.x >= 0) {
      SkeletonDijkstra(r.pruned, source, distance.ptr<float>(0), &touched, &heap);
      float far = 1.f;
      for (int32_t i : touched) far = std::max(far, distance.ptr<float>(0)[i]);
      cv::Mat level(1, 256, CV_8UC1);
      for (int v = 0; v < 256; ++v) level.at<uint8_t>(0, v) = static_cast<uint8_t>(v);
      cv::Mat lut;
      cv::applyColorMap(level, lut, cv::COLORMAP_JET);
      for (int32_t i : touched) {
        const float d = distance.ptr<float>(0)[i];
        const int v = std::clamp(static_cast<int>(d / far * 255.f), 0, 255);
        tile.at<cv::Vec3b>(i / size.width, i % size.width) = lut.at<cv::Vec3b>(0, v);
        distance.ptr<float>(0)[i] = kInf;
      }
    }
    for (int j = 0; j < n; ++j) {
      const ImagePoint& q = features.points[static_cast<size_t>(j)].position;
      const cv::Point p(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
      if (static_cast<size_t>(j) < r.anchors.size() && r.anchors[static_cast<size_t>(j)].x >= 0) {
        cv::line(tile, p, r.anchors[static_cast<size_t>(j)], cv::Scalar(200, 200, 200), 1);
      }
      const bool own = !is_cog && static_cast<int>(t) == j;
      cv::circle(tile, p, own ? 6 : 3, own ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 255, 255), own ? 2 : cv::FILLED,
                 cv::LINE_AA);
      if (own) continue;
      const float d = is_cog ? (static_cast<size_t>(j) < features.from_cog.size() ? features.from_cog[static_cast<size_t>(j)] : kInf)
                             : (features.geodesic.size() == static_cast<size_t>(n * n) ? features.Geodesic(static_cast<int>(t), j) : kInf);
      char text[32];
      if (std::isfinite(d)) std::snprintf(text, sizeof text, "%.0f", static_cast<double>(d));
      else std::snprintf(text, sizeof text, "inf");
      int baseline = 0;
      const cv::Size extent = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline);
      // Beside the point, on whichever side keeps the number inside the tile.
      cv::Point at = p + cv::Point(5, -5);
      if (at.x + extent.width > box.x + box.width) at.x = p.x - 5 - extent.width;
      if (at.y - extent.height < box.y) at.y = p.y + 5 + extent.height;
      cv::putText(tile, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
    if (is_cog && source.x >= 0) cv::drawMarker(tile, source, cv::Scalar(255, 0, 255), cv::MARKER_CROSS, 9, 2);
    // A title strip above the crop, so that the title never covers a point.
    cv::Mat crop;
    cv::copyMakeBorder(tile(box), crop, 18, 0, 0, 1, cv::BORDER_CONSTANT, cv::Scalar(20, 20, 20));
    char title[32];
    if (is_cog) std::snprintf(title, sizeof title, "from CoG");
    else std::snprintf(title, sizeof title, "map %zu", t + 1);
    cv::putText(crop, title, cv::Point(4, 13), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    tiles.push_back(crop);
  }
  cv::Mat panel;
  cv::hconcat(tiles, panel);
  return panel;
}

}  // namespace geomocap::features
