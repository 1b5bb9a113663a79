#include "geomocap/features/torso.h"

#include <algorithm>
#include <cmath>

namespace geomocap::features {

namespace {

constexpr float kFar = 1e20f;

// Felzenszwalb-Huttenlocher: out[q] = min_p (q - p)^2 + f[p], the lower envelope of parabolas
// rooted at every p, in O(n).
void Transform1D(const float* f, int n, float* out, int* v, float* z) {
  auto intersect = [&](int q, int p) {
    const double fq = static_cast<double>(f[q]) + static_cast<double>(q) * q;
    const double fp = static_cast<double>(f[p]) + static_cast<double>(p) * p;
    return static_cast<float>((fq - fp) / (2.0 * (q - p)));
  };
  int k = 0;
  v[0] = 0;
  z[0] = -kFar;
  z[1] = kFar;
  for (int q = 1; q < n; ++q) {
    float s = intersect(q, v[k]);
    while (s <= z[k]) s = intersect(q, v[--k]);
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kFar;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<float>(q)) ++k;
    const float dq = static_cast<float>(q - v[k]);
    out[q] = dq * dq + f[v[k]];
  }
}

// Exact squared Euclidean distance from every pixel of `mask` to its nearest zero pixel, into
// context->squared (row-major, mask-sized); columns first, then rows. Pixels outside `mask` do
// not count as background.
void SquaredDistanceToBackground(const cv::Mat& mask, TorsoContext* c) {
  const int w = mask.cols, h = mask.rows;
  c->squared.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  const size_t longest = static_cast<size_t>(std::max(w, h));
  c->line.resize(longest);
  c->envelope_v.resize(longest);
  c->envelope_z.resize(longest + 1);
  float* in = c->line.data();
  float* g = c->squared.data();
  const size_t stride = static_cast<size_t>(w);
  // Columns: the input is 0 or infinite, so the 1D transform is the squared run length to the
  // nearest background pixel above or below: two scans over rows, row-major and cache-friendly.
  // Steps are counted in floats (exact below 2^24) and squared at the end.
  for (int y = 0; y < h; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    float* row = g + static_cast<size_t>(y) * stride;
    const float* above = y > 0 ? row - stride : nullptr;
    for (int x = 0; x < w; ++x) row[x] = m[x] == 0 ? 0.f : (above ? above[x] + 1.f : kFar);
  }
  for (int y = h - 2; y >= 0; --y) {
    float* row = g + static_cast<size_t>(y) * stride;
    const float* below = row + stride;
    for (int x = 0; x < w; ++x) row[x] = std::min(row[x], below[x] + 1.f);
  }
  for (size_t i = 0; i < c->squared.size(); ++i) g[i] = g[i] >= kFar ? kFar : g[i] * g[i];
  for (int y = 0; y < h; ++y) {
    float* row = g + static_cast<size_t>(y) * stride;
    std::copy(row, row + w, in);
    Transform1D(in, w, row, c->envelope_v.data(), c->envelope_z.data());
  }
}

}  // namespace

bool TorsoOptions::IsValid(std::string* error) const {
  if (!(erosion_fraction >= 0.f && erosion_fraction < 0.5f)) {
    if (error) *error = "torso erosion_fraction must be in [0, 0.5)";
    return false;
  }
  if (!(min_area_fraction >= 0.f && min_area_fraction < 1.f)) {
    if (error) *error = "torso min_area_fraction must be in [0, 1)";
    return false;
  }
  if (cell_px < 1 || cell_px > 16) {
    if (error) *error = "torso cell_px must be in [1, 16]";
    return false;
  }
  return true;
}

TorsoAxis ComputeTorsoAxis(const cv::Mat& silhouette, cv::Rect box, double height_px, const TorsoOptions& options,
                           TorsoContext* context) {
  TorsoAxis axis;
  box &= cv::Rect(0, 0, silhouette.cols, silhouette.rows);
  if (box.empty()) return axis;
  // Erosion by a disc of radius r = the pixels farther than r from the background: one exact
  // Euclidean distance transform (O(N), separable) serves every radius tried.
  const cv::Rect roi(box.x - 1, box.y - 1, box.width + 2, box.height + 2);
  const cv::Rect clipped = roi & cv::Rect(0, 0, silhouette.cols, silhouette.rows);
  // With cells of c x c pixels, the transform runs on the coarse grid (a cell is foreground when
  // at least half its pixels are), framed by one background cell as the pixel ROI is by one
  // background pixel; every length below is in cells and positions map back to pixel centres.
  // Cells never coarser than 2.5 cells per erosion radius: small subjects stay at full
  // resolution.
  const double nominal_radius = static_cast<double>(options.erosion_fraction) * height_px;
  const int cell = std::clamp(static_cast<int>(nominal_radius / 2.5), 1, std::max(1, options.cell_px));
  const double scale = cell;
  cv::Mat grid = silhouette(clipped);
  double origin_x = clipped.x, origin_y = clipped.y;  // image position of grid cell (0, 0)'s corner
  if (cell > 1) {
    const int cw = (clipped.width + cell - 1) / cell, ch = (clipped.height + cell - 1) / cell;
    const int gw = cw + 2, gh = ch + 2;
    context->coarse.assign(static_cast<size_t>(gw) * static_cast<size_t>(gh), 0);
    context->counts.assign(static_cast<size_t>(cw), 0);
    for (int cy = 0; cy < ch; ++cy) {
      std::fill(context->counts.begin(), context->counts.end(), 0);
      const int y0 = clipped.y + cy * cell, y1 = std::min(clipped.y + clipped.height, y0 + cell);
      for (int y = y0; y < y1; ++y) {
        const uint8_t* row = silhouette.ptr<uint8_t>(y) + clipped.x;
        int x = 0;
        for (int cx = 0; cx < cw; ++cx) {
          int n = 0;
          for (const int end = std::min(clipped.width, x + cell); x < end; ++x) n += row[x] != 0 ? 1 : 0;
          context->counts[static_cast<size_t>(cx)] += n;
        }
      }
      uint8_t* out = context->coarse.data() + static_cast<size_t>(cy + 1) * static_cast<size_t>(gw) + 1;
      for (int cx = 0; cx < cw; ++cx) {
        const int area = std::min(cell, clipped.width - cx * cell) * (y1 - y0);
        out[cx] = 2 * context->counts[static_cast<size_t>(cx)] >= area ? 255 : 0;
      }
    }
    grid = cv::Mat(gh, gw, CV_8UC1, context->coarse.data());
    origin_x -= cell;
    origin_y -= cell;
  }
  SquaredDistanceToBackground(grid, context);
  const int w = grid.cols, h = grid.rows;
  const std::vector<float>& d2 = context->squared;
  long total = 0;
  for (float v : d2) total += v > 0.f ? 1 : 0;
  // Cell (x, y) of the grid -> the image coordinates of its centre.
  // A cell's distance (centre to the nearest background cell's centre) overstates the pixel
  // distance by up to half a cell: thresholds on the grid add that half cell.
  const double slack = cell > 1 ? 0.5 : 0.0;
  const auto to_x = [&](double x) { return origin_x + (x + 0.5) * scale - 0.5; };
  const auto to_y = [&](double y) { return origin_y + (y + 0.5) * scale - 0.5; };
  double radius = static_cast<double>(options.erosion_fraction) * height_px / scale;  // in cells
  // Thesis 3.3.1: the top of the silhouette after an erosion by half the torso element, so that
  // raised arms do not count; the opening's top (that row moved back up by the half radius)
  // is the head height limit.
  {
    const float half2 = static_cast<float>((0.5 * radius + slack) * (0.5 * radius + slack));
    for (int y = 0; y < h && axis.eroded_top_y < 0; ++y) {
      const float* d = d2.data() + static_cast<size_t>(y) * static_cast<size_t>(w);
      for (int x = 0; x < w; ++x) {
        if (d[x] > half2) {
          // The top pixel row of the cell: with 1-pixel cells, the row itself.
          axis.eroded_top_y = static_cast<int>(origin_y) + y * cell;
          axis.head_limit_y = std::max(static_cast<double>(box.y), static_cast<double>(axis.eroded_top_y) - 0.5 * radius * scale);
          break;
        }
      }
    }
  }
  for (int attempt = 0; attempt < 5; ++attempt) {
    // Moments of the eroded area (eq 2.15), accumulated about the ROI origin.
    double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m02 = 0, m11 = 0;
    const float r2 = radius > 0 ? static_cast<float>((radius + slack) * (radius + slack)) : 0.f;
    for (int y = 0; y < h; ++y) {
      const float* d = d2.data() + static_cast<size_t>(y) * static_cast<size_t>(w);
      for (int x = 0; x < w; ++x) {
        if (!(d[x] > r2)) continue;
        const double fx = x, fy = y;
        m00 += 1;
        m10 += fx;
        m01 += fy;
        m20 += fx * fx;
        m02 += fy * fy;
        m11 += fx * fy;
      }
    }
    const bool last = attempt == 4;
    if (m00 >= 3 && (m00 >= static_cast<double>(options.min_area_fraction) * static_cast<double>(total) || last)) {
      const double xb = m10 / m00, yb = m01 / m00;
      const double mu20 = m20 - m00 * xb * xb, mu02 = m02 - m00 * yb * yb, mu11 = m11 - m00 * xb * yb;
      axis.valid = true;
      // eq 2.13 with atan2, so that mu20 == mu02 is defined and the quadrant is right.
      axis.angle_rad = 0.5 * std::atan2(2 * mu11, mu20 - mu02);
      axis.centre = cv::Point2d(to_x(xb), to_y(yb));
      axis.radius_px = radius * scale;
      axis.area = static_cast<long>(m00 * scale * scale);
      return axis;
    }
    // Too little left: a thin or small subject. Halve the radius; the last try is the whole
    // silhouette (radius 0).
    radius = attempt >= 3 ? 0.0 : radius * 0.5;
  }
  return axis;
}

}  // namespace geomocap::features
