#include "mask_ops.h"

#include <algorithm>
#include <cstring>

namespace geomocap::segment::detail {
namespace {

// Min (erode: AND, neutral 255) or max (dilate: OR, neutral 0) of 0 / 255 pixels over the
// square; first along rows into `scratch`, then down the columns back into the mask.
template <bool kErode>
void MorphRect(cv::Mat& mask, int radius, std::vector<uint8_t>* scratch) {
  if (radius <= 0 || mask.empty()) return;
  CV_Assert(mask.type() == CV_8UC1);
  const int w = mask.cols, h = mask.rows, r = radius;
  const uint8_t neutral = kErode ? 255 : 0;
  const size_t padded = static_cast<size_t>(w + 2 * r);
  scratch->resize(static_cast<size_t>(w) * static_cast<size_t>(h) + padded);
  uint8_t* rows = scratch->data();
  uint8_t* line = rows + static_cast<size_t>(w) * static_cast<size_t>(h);
  std::memset(line, neutral, static_cast<size_t>(r));
  std::memset(line + r + w, neutral, static_cast<size_t>(r));
  for (int y = 0; y < h; ++y) {
    std::memcpy(line + r, mask.ptr<uint8_t>(y), static_cast<size_t>(w));
    uint8_t* out = rows + static_cast<size_t>(y) * static_cast<size_t>(w);
    std::memcpy(out, line, static_cast<size_t>(w));
    for (int d = 1; d <= 2 * r; ++d) {
      const uint8_t* in = line + d;
      if constexpr (kErode) {
        for (int x = 0; x < w; ++x) out[x] &= in[x];
      } else {
        for (int x = 0; x < w; ++x) out[x] |= in[x];
      }
    }
  }
  for (int y = 0; y < h; ++y) {
    const int y0 = std::max(0, y - r), y1 = std::min(h - 1, y + r);
    uint8_t* out = mask.ptr<uint8_t>(y);
    std::memcpy(out, rows + static_cast<size_t>(y0) * static_cast<size_t>(w), static_cast<size_t>(w));
    for (int yy = y0 + 1; yy <= y1; ++yy) {
      const uint8_t* in = rows + static_cast<size_t>(yy) * static_cast<size_t>(w);
      if constexpr (kErode) {
        for (int x = 0; x < w; ++x) out[x] &= in[x];
      } else {
        for (int x = 0; x < w; ++x) out[x] |= in[x];
      }
    }
  }
}

// The first x >= from where the pixel is not of the kind `set` (non-zero when true), or w.
// Masks hold 0 and 255: eight equal bytes are skipped at once.
int Skip(const uint8_t* p, int from, int w, bool set) {
  const uint64_t whole = set ? ~uint64_t{0} : 0;
  int x = from;
  while (x + 8 <= w) {
    uint64_t word;
    std::memcpy(&word, p + x, sizeof word);
    if (word != whole) break;
    x += 8;
  }
  while (x < w && (p[x] != 0) == set) ++x;
  return x;
}

}  // namespace

void ErodeRect(cv::Mat& mask, int radius, std::vector<uint8_t>* scratch) { MorphRect<true>(mask, radius, scratch); }
void DilateRect(cv::Mat& mask, int radius, std::vector<uint8_t>* scratch) { MorphRect<false>(mask, radius, scratch); }

int RunLabeller::Find(int r) {
  while (runs_[static_cast<size_t>(r)].parent != r) {
    Run& run = runs_[static_cast<size_t>(r)];
    run.parent = runs_[static_cast<size_t>(run.parent)].parent;  // path halving
    r = run.parent;
  }
  return r;
}

void RunLabeller::Label(const cv::Mat& mask, bool value, int connectivity) {
  CV_Assert(mask.type() == CV_8UC1);
  runs_.clear();
  row_start_.clear();
  const int w = mask.cols;
  // 8-connected runs of consecutive rows touch when their spans overlap once widened by one.
  const int slack = connectivity == 8 ? 1 : 0;
  for (int y = 0; y < mask.rows; ++y) {
    row_start_.push_back(static_cast<int>(runs_.size()));
    const uint8_t* p = mask.ptr<uint8_t>(y);
    int x = 0;
    while (x < w) {
      x = Skip(p, x, w, !value);
      if (x == w) break;
      const int x0 = x;
      x = Skip(p, x, w, value);
      const int id = static_cast<int>(runs_.size());
      runs_.push_back(Run{y, x0, x, id});
    }
    if (y == 0) continue;
    // Merge with the previous row's runs: both lists are sorted, one pass.
    size_t a = static_cast<size_t>(row_start_[static_cast<size_t>(y - 1)]);
    const size_t a_end = static_cast<size_t>(row_start_[static_cast<size_t>(y)]);
    for (size_t b = a_end; b < runs_.size() && a < a_end;) {
      const Run& up = runs_[a];
      const Run& cur = runs_[b];
      if (up.x1 + slack <= cur.x0) {
        ++a;
        continue;
      }
      if (cur.x1 + slack <= up.x0) {
        ++b;
        continue;
      }
      const int ra = Find(static_cast<int>(a)), rb = Find(static_cast<int>(b));
      if (ra != rb) runs_[static_cast<size_t>(std::max(ra, rb))].parent = std::min(ra, rb);
      // Advance whichever ends first; the other may touch the next run too.
      if (up.x1 < cur.x1) {
        ++a;
      } else {
        ++b;
      }
    }
  }
  row_start_.push_back(static_cast<int>(runs_.size()));
  area_.assign(runs_.size(), 0);
  flag_.assign(runs_.size(), 0);
  for (size_t i = 0; i < runs_.size(); ++i) {
    const int root = Find(static_cast<int>(i));
    runs_[i].parent = root;  // fully compressed from here on
    area_[static_cast<size_t>(root)] += runs_[i].x1 - runs_[i].x0;
  }
}

BlobStats RunLabeller::LargestBlob(cv::Mat& mask, bool keep_only, double join_gap, double join_min_area,
                                   double join_large_area, double join_large_gap) {
  Label(mask, true, 8);
  BlobStats out;
  int best = -1;
  for (size_t i = 0; i < runs_.size(); ++i) {
    if (runs_[i].parent != static_cast<int>(i)) continue;
    ++out.components;
    if (area_[i] > out.area) out.area = area_[i], best = static_cast<int>(i);
  }
  if (best < 0) return out;
  int y_top = mask.rows, y_bottom = 0;
  for (const Run& run : runs_) {
    if (run.parent == best) y_top = std::min(y_top, run.y), y_bottom = std::max(y_bottom, run.y + 1);
  }
  // flag_: 1 = kept. A component is joined when one of its runs lies within the gap of a run
  // kept already (the largest's, or one joined before it: a hand beyond a joined forearm): rows
  // within the gap, then the horizontal distance between the spans. A large component (half a
  // body cut at the waist by a shirt stripe of the wall's colour) joins across a wider gap.
  // Passes repeat while they join something, a few at most.
  flag_[static_cast<size_t>(best)] = 1;
  const int height = y_bottom - y_top;
  const int gap = static_cast<int>(join_gap * height);
  const int large_gap = std::max(gap, static_cast<int>(join_large_gap * height));
  if (keep_only && gap > 0) {
    const long best_area = out.area;
    const long min_area = std::max<long>(1, static_cast<long>(join_min_area * static_cast<double>(best_area)));
    const long large_area = join_large_area > 0 ? static_cast<long>(join_large_area * static_cast<double>(best_area)) : best_area + 1;
    bool joined = true;
    for (int pass = 0; pass < 4 && joined; ++pass) {
      joined = false;
      if (pass > 0) {  // the rows of what is kept now
        for (const Run& run : runs_) {
          if (flag_[static_cast<size_t>(run.parent)]) y_top = std::min(y_top, run.y), y_bottom = std::max(y_bottom, run.y + 1);
        }
      }
      for (const Run& run : runs_) {
        const size_t root = static_cast<size_t>(run.parent);
        if (flag_[root] || area_[root] < min_area) continue;
        const int g = area_[root] >= large_area ? large_gap : gap;
        if (run.y < y_top - g || run.y >= y_bottom + g) continue;
        const long g2 = static_cast<long>(g) * g;
        for (int y = std::max(0, run.y - g); y <= std::min(mask.rows - 1, run.y + g) && !flag_[root]; ++y) {
          const long dy = y - run.y;
          for (int i = row_start_[static_cast<size_t>(y)]; i < row_start_[static_cast<size_t>(y) + 1]; ++i) {
            const Run& m = runs_[static_cast<size_t>(i)];
            if (!flag_[static_cast<size_t>(m.parent)] || m.parent == run.parent) continue;
            const long dx = std::max({0, m.x0 - (run.x1 - 1), run.x0 - (m.x1 - 1)});
            if (dx * dx + dy * dy <= g2) {
              flag_[root] = 1;
              ++out.joined;
              out.area += area_[root];
              joined = true;
              break;
            }
          }
        }
      }
    }
  }
  int x0 = mask.cols, y0 = mask.rows, x1 = 0, y1 = 0;
  for (const Run& run : runs_) {
    if (!flag_[static_cast<size_t>(run.parent)]) {
      if (keep_only) std::memset(mask.ptr<uint8_t>(run.y) + run.x0, 0, static_cast<size_t>(run.x1 - run.x0));
      continue;
    }
    x0 = std::min(x0, run.x0), x1 = std::max(x1, run.x1);
    y0 = std::min(y0, run.y), y1 = std::max(y1, run.y + 1);
  }
  out.box = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  return out;
}

long RunLabeller::FillHoles(cv::Mat& mask, long max_area, const RunScore& score, double min_mean_score) {
  Label(mask, false, 4);
  const int w = mask.cols, h = mask.rows;
  for (const Run& run : runs_) {
    if (run.y == 0 || run.y == h - 1 || run.x0 == 0 || run.x1 == w) flag_[static_cast<size_t>(run.parent)] = 1;
  }
  if (score) {
    score_.assign(runs_.size(), 0.0);
    for (const Run& run : runs_) {
      const size_t root = static_cast<size_t>(run.parent);
      if (!flag_[root] && area_[root] > max_area) score_[root] += score(run.y, run.x0, run.x1);
    }
  }
  long filled = 0;
  for (const Run& run : runs_) {
    const size_t root = static_cast<size_t>(run.parent);
    if (flag_[root]) continue;
    if (area_[root] > max_area && !(score && score_[root] >= min_mean_score * static_cast<double>(area_[root]))) continue;
    std::memset(mask.ptr<uint8_t>(run.y) + run.x0, 255, static_cast<size_t>(run.x1 - run.x0));
    filled += run.x1 - run.x0;
  }
  return filled;
}

long RunLabeller::KeepSeeded(cv::Mat& mask, const cv::Mat& seeds) {
  CV_Assert(seeds.type() == CV_8UC1 && seeds.size() == mask.size());
  Label(mask, true, 8);
  for (const Run& run : runs_) {
    const size_t root = static_cast<size_t>(run.parent);
    if (flag_[root]) continue;
    const uint8_t* p = seeds.ptr<uint8_t>(run.y);
    for (int x = run.x0; x < run.x1; ++x) {
      if (p[x]) {
        flag_[root] = 1;
        break;
      }
    }
  }
  long kept = 0;
  for (const Run& run : runs_) {
    if (flag_[static_cast<size_t>(run.parent)]) {
      kept += run.x1 - run.x0;
    } else {
      std::memset(mask.ptr<uint8_t>(run.y) + run.x0, 0, static_cast<size_t>(run.x1 - run.x0));
    }
  }
  return kept;
}

long RunLabeller::KeepIf(cv::Mat& mask, int n, const RunSums& add, const std::function<bool(const double* sums)>& keep) {
  Label(mask, true, 8);
  const size_t k = static_cast<size_t>(n);
  sums_.assign(runs_.size() * k, 0.0);
  for (const Run& run : runs_) add(run.y, run.x0, run.x1, sums_.data() + static_cast<size_t>(run.parent) * k);
  // flag_: per root, 0 undecided, 1 kept, 2 cleared.
  flag_.assign(runs_.size(), 0);
  long kept = 0;
  for (const Run& run : runs_) {
    const size_t root = static_cast<size_t>(run.parent);
    if (flag_[root] == 0) flag_[root] = keep(sums_.data() + root * k) ? 1 : 2;
    if (flag_[root] == 1) {
      kept += run.x1 - run.x0;
    } else {
      std::memset(mask.ptr<uint8_t>(run.y) + run.x0, 0, static_cast<size_t>(run.x1 - run.x0));
    }
  }
  return kept;
}

}  // namespace geomocap::segment::detail
