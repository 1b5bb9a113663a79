#include "geomocap/features/silhouette.h"

#include <algorithm>
#include <cassert>
#include <cstring>

namespace geomocap::features {
namespace {

uint64_t Load64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// True when some byte of v is zero (the classic bit trick, exact).
bool HasZeroByte(uint64_t v) {
  return ((v - 0x0101010101010101ULL) & ~v & 0x8080808080808080ULL) != 0;
}

// Appends the runs of one row; skips uniform 8-byte words so that empty background and solid
// body rows cost about a load per eight pixels.
void ScanRow(const uint8_t* row, int width, int y, std::vector<Run>* runs) {
  int x = 0;
  while (x < width) {
    while (x + 8 <= width && Load64(row + x) == 0) x += 8;
    while (x < width && row[x] == 0) ++x;
    if (x >= width) break;
    const int start = x;
    while (x + 8 <= width && !HasZeroByte(Load64(row + x))) x += 8;
    while (x < width && row[x] != 0) ++x;
    runs->push_back(Run{y, start, x - 1});
  }
}

int32_t Find(std::vector<int32_t>& parent, int32_t i) {
  while (parent[static_cast<size_t>(i)] != i) {
    const int32_t grand = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
    parent[static_cast<size_t>(i)] = grand;  // path halving
    i = grand;
  }
  return i;
}

// The smaller index becomes the root, so a component's root is its first run in row-major
// order: that makes the tie-break between equal areas independent of union order.
void Union(std::vector<int32_t>& parent, int32_t a, int32_t b) {
  const int32_t ra = Find(parent, a);
  const int32_t rb = Find(parent, b);
  if (ra < rb) {
    parent[static_cast<size_t>(rb)] = ra;
  } else if (rb < ra) {
    parent[static_cast<size_t>(ra)] = rb;
  }
}

}  // namespace

void RunSilhouette::RowRange(int y, int* begin, int* end) const {
  if (runs.empty() || y < top || y > bottom) {
    *begin = *end = 0;
    return;
  }
  *begin = row_begin[static_cast<size_t>(y - top)];
  *end = row_begin[static_cast<size_t>(y - top + 1)];
}

int RunSilhouette::FindRun(int x, int y) const {
  int begin = 0;
  int end = 0;
  RowRange(y, &begin, &end);
  // Rows hold few runs; binary search keeps pathological combs fast too.
  const auto first = runs.begin() + begin;
  const auto last = runs.begin() + end;
  const auto it = std::upper_bound(first, last, x, [](int value, const Run& r) { return value < r.x0; });
  if (it == first) return -1;
  const auto& run = *(it - 1);
  return x <= run.x1 ? static_cast<int>(it - 1 - runs.begin()) : -1;
}

void ExtractLargestComponent(const cv::Mat& mask, SilhouetteContext* context, RunSilhouette* out) {
  assert(mask.type() == CV_8UC1);
  assert(context != nullptr && out != nullptr);
  SilhouetteContext& ctx = *context;
  ctx.all_runs.clear();
  ctx.row_first_run.resize(static_cast<size_t>(mask.rows) + 1);

  for (int y = 0; y < mask.rows; ++y) {
    ctx.row_first_run[static_cast<size_t>(y)] = static_cast<int32_t>(ctx.all_runs.size());
    ScanRow(mask.ptr<uint8_t>(y), mask.cols, y, &ctx.all_runs);
  }
  ctx.row_first_run[static_cast<size_t>(mask.rows)] = static_cast<int32_t>(ctx.all_runs.size());

  const auto n = static_cast<int32_t>(ctx.all_runs.size());
  ctx.parent.resize(static_cast<size_t>(n));
  for (int32_t i = 0; i < n; ++i) ctx.parent[static_cast<size_t>(i)] = i;

  // Link each run to the runs of the row above that touch it with 8-connectivity.
  for (int y = 1; y < mask.rows; ++y) {
    const int32_t p_begin = ctx.row_first_run[static_cast<size_t>(y - 1)];
    const int32_t p_end = ctx.row_first_run[static_cast<size_t>(y)];
    const int32_t c_end = ctx.row_first_run[static_cast<size_t>(y + 1)];
    int32_t j = p_begin;
    for (int32_t i = p_end; i < c_end; ++i) {
      const Run& r = ctx.all_runs[static_cast<size_t>(i)];
      while (j < p_end && ctx.all_runs[static_cast<size_t>(j)].x1 < r.x0 - 1) ++j;
      for (int32_t k = j; k < p_end && ctx.all_runs[static_cast<size_t>(k)].x0 <= r.x1 + 1; ++k) {
        Union(ctx.parent, i, k);
      }
    }
  }

  ctx.root_area.assign(static_cast<size_t>(n), 0);
  int components = 0;
  long total_area = 0;
  for (int32_t i = 0; i < n; ++i) {
    const int32_t root = Find(ctx.parent, i);
    if (root == i) ++components;
    const long len = ctx.all_runs[static_cast<size_t>(i)].length();
    ctx.root_area[static_cast<size_t>(root)] += len;
    total_area += len;
  }
  int32_t best = -1;
  for (int32_t i = 0; i < n; ++i) {
    if (ctx.parent[static_cast<size_t>(i)] != i) continue;
    if (best < 0 || ctx.root_area[static_cast<size_t>(i)] > ctx.root_area[static_cast<size_t>(best)]) best = i;
  }

  out->image_size = mask.size();
  out->runs.clear();
  out->row_begin.clear();
  out->component_count = components;
  out->dropped_components = components > 0 ? components - 1 : 0;
  out->area = best >= 0 ? ctx.root_area[static_cast<size_t>(best)] : 0;
  out->dropped_area = total_area - out->area;
  out->top = 0;
  out->bottom = -1;
  out->bounding_box = cv::Rect();
  if (best < 0) return;

  int x_min = mask.cols;
  int x_max = -1;
  for (int32_t i = best; i < n; ++i) {
    if (Find(ctx.parent, i) != best) continue;
    const Run& r = ctx.all_runs[static_cast<size_t>(i)];
    out->runs.push_back(r);
    x_min = std::min(x_min, r.x0);
    x_max = std::max(x_max, r.x1);
  }
  out->top = out->runs.front().y;
  out->bottom = out->runs.back().y;
  out->row_begin.assign(static_cast<size_t>(out->bottom - out->top + 2), 0);
  // Counting sort by row: runs are already in row-major order, so this only fills offsets.
  size_t k = 0;
  for (int y = out->top; y <= out->bottom; ++y) {
    out->row_begin[static_cast<size_t>(y - out->top)] = static_cast<int32_t>(k);
    while (k < out->runs.size() && out->runs[k].y == y) ++k;
  }
  out->row_begin.back() = static_cast<int32_t>(out->runs.size());
  out->bounding_box = cv::Rect(x_min, out->top, x_max - x_min + 1, out->bottom - out->top + 1);
}

void Rasterize(const RunSilhouette& silhouette, cv::Mat* mask) {
  mask->create(silhouette.image_size, CV_8UC1);
  // Row by row: Mat::setTo allocates on every call, and this runs once per frame.
  for (int y = 0; y < mask->rows; ++y) std::memset(mask->ptr<uint8_t>(y), 0, static_cast<size_t>(mask->cols));
  for (const Run& r : silhouette.runs) {
    std::memset(mask->ptr<uint8_t>(r.y) + r.x0, 255, static_cast<size_t>(r.length()));
  }
}

}  // namespace geomocap::features
