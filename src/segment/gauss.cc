// kGauss: a Gaussian per pixel (mean and deviation), colour and texture evidence, hysteresis
// with a temporal prior, shadows grown from texture-preserving seeds. segmenter.h says why.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "segmenter_impl.h"

namespace geomocap::segment::detail {
namespace {

// For a noise of deviation s per channel, the median of the largest of the three channels'
// absolute changes is 1.265 s: (2 Phi(t / s) - 1)^3 = 1/2.
constexpr float kNoiseOfMedian = 1.265f;
// A cell of the sparse look has something in it when its hits pass the noise's rate by this
// many binomial deviations (Sample).
constexpr double kHitSigmas = 4.0;
// Saturated channels say nothing: a brighter frame clips where the model did not.
constexpr float kSaturated = 250.f;
// The local gain: cells of a twentieth of the frame's width (a multiple of the sparse grid's
// step), within this factor of the frame's gain.
constexpr int kGainCellsAcross = 20;
constexpr float kMaxLocalGain = 1.3f;
// The deviation, range and luma of the model adapt a row in this many per adaptation step.
constexpr int kAdaptRowGroups = 4;
// Growth needs the pixel's own change at this share of the threshold, squared (the 3x3 mean
// reaching the whole): a camouflaged forearm, 2-3 deviations a pixel, grows along its mean,
// while a background pixel beside a strong edge, whose mean the edge lifts, is mostly below it
// (bench/segmentation_hard: tips inside 69.8 -> 73.8 % on jacks before a beige wall, 91.6 ->
// 96.2 % on the wave, IoU up; own at the whole threshold lost the forearms). A quarter gained
// a little more there but let a lighting ramp's mismatch grow (Gauss.FollowsALightingRamp...).
constexpr float kOwnShare2 = 0.5f;
// How far a shadow reaches past its texture-preserving core: a soft edge's width, pixels ...
constexpr int kPenumbraPx = 5;
// ... changing by at most this darkening ratio per pixel: a penumbra is a ramp (a 5 px one
// lightens by about 0.1 a pixel), while a light shoe standing in the shadow is a step
// (bench/segmentation_hard raise hands: both feet lost in every frame when the growth took
// any dark pixel).
constexpr float kPenumbraStep = 0.2f;
// At least this share of a shadow's rim fades out, darkening ratio kShadowRim or lighter there
// (RemoveShadows): dark shoes on a grey floor, with its chromaticity and no texture to lose,
// seeded "shadows" whose whole rim is the shoe's own ratio, 0.4-0.55 (bench/segmentation_hard
// dodge: the feet lost in a third of the frames). Not all of it: where a shadow meets the wall
// or a lit object its edge is a step too.
constexpr float kShadowRim = 0.8f;
constexpr double kShadowSoftRim = 0.4;
// Or the component keeps the floor's texture (RemoveShadows): a floor varying by at least
// kTextureMinCv of its luma (and 3 noise deviations), over at least kTextureTestMinPixels, and
// a ratio varying by at most kTextureRatioShare of that.
constexpr double kTextureMinCv = 0.05;
constexpr double kTextureTestMinPixels = 40;
constexpr double kTextureRatioShare = 0.4;

// (B + 2G + R) / 4 of a row.
GEOMOCAP_VECTOR_CLONES void LumaRow(const uint8_t* __restrict bgr, int w, float* __restrict out) {
  for (int x = 0; x < w; ++x) {
    out[x] = 0.25f * (static_cast<float>(bgr[3 * x]) + 2.f * static_cast<float>(bgr[3 * x + 1]) + static_cast<float>(bgr[3 * x + 2]));
  }
}

// The colour change of a row: the largest channel's distance from f to [g lo, g hi], the
// model's bounds (Bounds: its value widened toward its 3x3 range, so that a camera that moved by
// a pixel or a codec that blurred an edge changes little), each times the pixel's gain. A frame
// channel saturated says nothing below the bound, nor above it where the bound is bright.
// Channel by channel over the interleaved row (so that it vectorises), then the largest of each
// pixel's three; `scratch` holds 3 w values.
GEOMOCAP_VECTOR_CLONES void ChannelDistances(const uint8_t* __restrict f, const uint8_t* __restrict lo, const uint8_t* __restrict hi,
                                             const float* __restrict gain, int n, float* __restrict out) {
  for (int i = 0; i < n; ++i) {
    const float fv = static_cast<float>(f[i]);
    const float l = gain[i] * static_cast<float>(lo[i]), u = gain[i] * static_cast<float>(hi[i]);
    // A clipped frame channel is at least fv: never below the model, and above it only when the
    // model's bound is not bright itself.
    const bool clipped = fv >= kSaturated;
    const float above = clipped && u >= kSaturated ? 0.f : fv - u;
    out[i] = std::max(clipped ? 0.f : l - fv, above);
  }
}

// `gain` holds a pixel's gain, `gain3` room for 3 w values (each repeated per channel).
void ColourRow(const uint8_t* f, const uint8_t* lo, const uint8_t* hi, const float* gain, int w, float* gain3, float* scratch,
               float* out) {
  for (int x = 0; x < w; ++x) gain3[3 * x] = gain3[3 * x + 1] = gain3[3 * x + 2] = gain[x];
  ChannelDistances(f, lo, hi, gain3, 3 * w, scratch);
  for (int x = 0; x < w; ++x) out[x] = std::max({0.f, scratch[3 * x], scratch[3 * x + 1], scratch[3 * x + 2]});
}

// The model's bounds, rows [y0, y1) (reading the rows next to them): per channel its value
// widened toward the min and max of its 3x3 neighbourhood (clipped at the image's border) by
// `tolerance`; and, when `excess` is given, the excess deviation of an edge: `spread` x the
// widest channel's range, squared. `scratch` holds 6 rows of 3 w bytes.
void Bounds(const cv::Mat& model, float tolerance, int y0, int y1, cv::Mat* lo, cv::Mat* hi, float spread, cv::Mat* excess,
            std::vector<uint8_t>* scratch) {
  const int w = model.cols, h = model.rows, n = 3 * w;
  scratch->resize(6 * static_cast<size_t>(n));
  uint8_t* rmin = scratch->data();         // three rows' horizontal min ...
  uint8_t* rmax = rmin + 3 * static_cast<size_t>(n);  // ... and max
  for (int y = y0; y < y1; ++y) {
    for (int k = 0; k < 3; ++k) {
      const uint8_t* p = model.ptr<uint8_t>(std::clamp(y - 1 + k, 0, h - 1));
      uint8_t* a = rmin + static_cast<size_t>(k) * static_cast<size_t>(n);
      uint8_t* b = rmax + static_cast<size_t>(k) * static_cast<size_t>(n);
      auto clipped = [&](int i) {  // the first and last pixel: the neighbour beyond the border is left out
        const int l = i >= 3 ? i - 3 : i, r = i + 3 < n ? i + 3 : i;
        a[i] = std::min({p[l], p[i], p[r]});
        b[i] = std::max({p[l], p[i], p[r]});
      };
      for (int i = 0; i < std::min(3, n); ++i) clipped(i);
      for (int i = 3; i < n - 3; ++i) {
        a[i] = std::min({p[i - 3], p[i], p[i + 3]});
        b[i] = std::max({p[i - 3], p[i], p[i + 3]});
      }
      for (int i = std::max(3, n - 3); i < n; ++i) clipped(i);
    }
    const uint8_t* m = model.ptr<uint8_t>(y);
    uint8_t* a = lo->ptr<uint8_t>(y);
    uint8_t* b = hi->ptr<uint8_t>(y);
    float* e = excess != nullptr ? excess->ptr<float>(y) : nullptr;
    const size_t n2 = static_cast<size_t>(n);
    for (size_t i = 0; i < n2; ++i) {
      const uint8_t mn = std::min({rmin[i], rmin[n2 + i], rmin[2 * n2 + i]});
      const uint8_t mx = std::max({rmax[i], rmax[n2 + i], rmax[2 * n2 + i]});
      const float v = m[i];
      a[i] = static_cast<uint8_t>(v - tolerance * (v - static_cast<float>(mn)) + 0.5f);
      b[i] = static_cast<uint8_t>(v + tolerance * (static_cast<float>(mx) - v) + 0.5f);
      rmin[i] = static_cast<uint8_t>(mx - mn);  // the range, for the excess below (the first row is not read again)
    }
    if (e != nullptr) {
      for (int x = 0; x < w; ++x) {
        const int widest = std::max({rmin[3 * x], rmin[3 * x + 1], rmin[3 * x + 2]});
        const float dev = spread * static_cast<float>(widest);
        e[x] = dev * dev;
      }
    }
  }
}

// The texture change of row y: the mean of the two central-difference luma gradients' changes,
// frame against gain x model (`gain` indexed by x), times `weight`, for the pixels [x0, x1) into
// `out` (0 at x0, x1 - 1 and on the image's border rows).
void TextureRow(const cv::Mat& luma, const cv::Mat& luma_bg, const float* gain, float weight, int y, int x0, int x1, float* out) {
  const int h = luma.rows;
  std::fill(out + x0, out + x1, 0.f);
  if (y == 0 || y == h - 1) return;
  const float* f = luma.ptr<float>(y);
  const float* fu = luma.ptr<float>(y - 1);
  const float* fd = luma.ptr<float>(y + 1);
  const float* b = luma_bg.ptr<float>(y);
  const float* bu = luma_bg.ptr<float>(y - 1);
  const float* bd = luma_bg.ptr<float>(y + 1);
  const float k = 0.25f * weight;  // central differences are 2 x the gradient; two of them averaged
  for (int x = x0 + 1; x < x1 - 1; ++x) {
    const float gx = (f[x + 1] - f[x - 1]) - gain[x] * (b[x + 1] - b[x - 1]);
    const float gy = (fd[x] - fu[x]) - gain[x] * (bd[x] - bu[x]);
    out[x] = k * (std::abs(gx) + std::abs(gy));
  }
}

// Seeds: the 3x3 mean of the colour change, or the texture change, far above the noise.
// Growth: the 3x3 mean above it and the pixel's own change above a share of it (kOwnShare2), so
// that the mean does not carry a strong edge's change onto the background pixels next to it (a
// halo), nor one noisy pixel onto a plain patch; where the last silhouette was (`prev`), a lower
// threshold. Thresholds are squared deviations; the deviation is sqrt(noise2 + excess).
GEOMOCAP_VECTOR_CLONES void ClassifyRow(const float* __restrict own, const float* __restrict mean, const float* __restrict texture,
                                        const float* __restrict excess, const uint8_t* __restrict prev, float noise2, float seed2,
                                        float grow2, float prior2, float own_share2, int n, uint8_t* __restrict weak, uint8_t* __restrict strong) {
  for (int x = 0; x < n; ++x) {
    const float dev2 = noise2 + excess[x];
    const float seed_ev = std::max(mean[x], texture[x]);
    const float k2 = prev[x] ? prior2 : grow2;
    strong[x] = seed_ev * seed_ev > seed2 * dev2 ? 255 : 0;
    weak[x] = mean[x] * mean[x] > k2 * dev2 && own[x] * own[x] > own_share2 * k2 * dev2 ? 255 : 0;
  }
}

// 3x3 box mean of a CV_32FC1 image (clipped at the borders of `rect`: the mean of the pixels
// inside), in `rect` only, into the same pixels of `out`. `scratch` is reused.
void BoxMean3(const cv::Mat& in, cv::Rect rect, cv::Mat* out, std::vector<float>* scratch) {
  const int w = rect.width, h = rect.height;
  if (w <= 0 || h <= 0) return;
  scratch->resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  // Row sums of three (two at the ends, scaled to three), then column sums of three, / 9.
  for (int y = 0; y < h; ++y) {
    const float* p = in.ptr<float>(rect.y + y) + rect.x;
    float* o = scratch->data() + static_cast<size_t>(y) * static_cast<size_t>(w);
    if (w == 1) {
      o[0] = 3 * p[0];
      continue;
    }
    o[0] = 1.5f * (p[0] + p[1]);
    for (int x = 1; x < w - 1; ++x) o[x] = p[x - 1] + p[x] + p[x + 1];
    o[w - 1] = 1.5f * (p[w - 2] + p[w - 1]);
  }
  const float k = 1.f / 9.f;
  for (int y = 0; y < h; ++y) {
    const float* mid = scratch->data() + static_cast<size_t>(y) * static_cast<size_t>(w);
    const float* up = y > 0 ? mid - w : nullptr;
    const float* down = y + 1 < h ? mid + w : nullptr;
    float* o = out->ptr<float>(rect.y + y) + rect.x;
    if (up != nullptr && down != nullptr) {
      for (int x = 0; x < w; ++x) o[x] = k * (up[x] + mid[x] + down[x]);
    } else if (up != nullptr || down != nullptr) {
      const float* other = up != nullptr ? up : down;
      for (int x = 0; x < w; ++x) o[x] = 1.5f * k * (mid[x] + other[x]);
    } else {
      for (int x = 0; x < w; ++x) o[x] = 3.f * k * mid[x];
    }
  }
}

// The bounding box of the non-zero pixels of a CV_8UC1 mask, grown by `grow` within the image.
cv::Rect GrownBox(const cv::Mat& mask, int grow) {
  const cv::Rect b = cv::boundingRect(mask);
  if (b.empty()) return b;
  return cv::Rect(b.x - grow, b.y - grow, b.width + 2 * grow, b.height + 2 * grow) & cv::Rect(0, 0, mask.cols, mask.rows);
}

// Clears the pixels of `rect` of a CV_8UC1 image (Mat::setTo allocates).
void ClearRect(cv::Mat* m, cv::Rect rect) {
  for (int y = rect.y; y < rect.y + rect.height; ++y) std::memset(m->ptr<uint8_t>(y) + rect.x, 0, static_cast<size_t>(rect.width));
}

// The local gain (over the frame's) from the grid pixels of each cell away from the person
// whose frame is not clipped: the ratio of their sums, then the median of each cell's 3x3
// neighbourhood (a limb that moved out of the box biases a cell or two), clamped. A cell with
// too few such pixels, and none about it, takes 1: filling the cells about the person from
// farther ones carried a clipped wall's bias onto them (Gauss.FollowsALightingRamp...).
void LocalGain(Segmenter::State* state) {
  Segmenter::State& s = *state;
  constexpr int kMinSamples = 8;
  const size_t n = s.cell_gain.size();
  for (size_t i = 0; i < n; ++i) {
    s.cell_tmp[i] = s.cell_n[i] >= kMinSamples && s.cell_m[i] > 0 ? static_cast<float>(s.cell_f[i] / s.cell_m[i]) : 0.f;
  }
  float window[9];
  for (int cy = 0; cy < s.cells_y; ++cy) {
    for (int cx = 0; cx < s.cells_x; ++cx) {
      int k = 0;
      for (int y = std::max(0, cy - 1); y <= std::min(s.cells_y - 1, cy + 1); ++y) {
        for (int x = std::max(0, cx - 1); x <= std::min(s.cells_x - 1, cx + 1); ++x) {
          const float v = s.cell_tmp[static_cast<size_t>(y * s.cells_x + x)];
          if (v > 0) window[k++] = v;
        }
      }
      float g = 1.f;
      if (k > 0) {
        std::nth_element(window, window + k / 2, window + k);
        g = std::clamp(window[k / 2], 1.f / kMaxLocalGain, kMaxLocalGain);
      }
      s.cell_gain[static_cast<size_t>(cy * s.cells_x + cx)] = g;
    }
  }
}

// The gain of the pixels [x0, x1) of row y: `gain` times the local gain, bilinear between the
// cells' centres (constant beyond the outer ones), into out[x0, x1). The row's cell values
// first, then each span between two centres as a ramp (an addition a pixel: this runs on every
// row the segmenter reads).
void GainRow(Segmenter::State* state, float gain, int y, int x0, int x1, float* out) {
  Segmenter::State& s = *state;
  const float cell = static_cast<float>(s.gain_cell);
  const float fy = std::clamp((static_cast<float>(y) + 0.5f) / cell - 0.5f, 0.f, static_cast<float>(s.cells_y - 1));
  const int y0 = static_cast<int>(fy), y1 = std::min(y0 + 1, s.cells_y - 1);
  const float ty = fy - static_cast<float>(y0);
  const float* a = s.cell_gain.data() + static_cast<size_t>(y0 * s.cells_x);
  const float* b = s.cell_gain.data() + static_cast<size_t>(y1 * s.cells_x);
  float* v = s.cell_row.data();
  for (int c = 0; c < s.cells_x; ++c) v[c] = gain * (a[c] + ty * (b[c] - a[c]));
  // Cell c's centre is at x = c cell + cell / 2 - 0.5 (gain_cell is even): pixels below
  // c cell + cell / 2 lie before it. Each span is written from its start, so that it vectorises.
  const int half = s.gain_cell / 2, last = s.cells_x - 1;
  auto ramp = [out](int from, int to, float base, float step) {
    for (int i = from; i < to; ++i) out[i] = base + static_cast<float>(i - from) * step;
  };
  int x = x0;
  const int lead = std::min(x1, half);
  if (x < lead) std::fill(out + x, out + lead, v[0]), x = lead;
  for (int c = 0; c < last && x < x1; ++c) {
    const int end = std::min(x1, (c + 1) * s.gain_cell + half);
    if (x >= end) continue;
    const float step = (v[c + 1] - v[c]) / cell;
    ramp(x, end, v[c] + (static_cast<float>(x - c * s.gain_cell - half) + 0.5f) * step, step);
    x = end;
  }
  if (x < x1) std::fill(out + x, out + x1, v[last]);
}

// One look at a 4x4 grid of the frame: the sensor noise (grey levels, one channel), from the
// change of the grid pixels away from the previous silhouette (the median of the largest of three
// channels' absolute changes is 1.265 deviations), and where the person can be: the grid pixels
// whose change reaches 0.7 of the growth threshold (`grow2`: squared deviations) and the last
// silhouette, each grown by a margin (a limb moving fast, a camouflaged one whose grid pixels
// changed less). The rest of the frame is background without a closer look.
cv::Rect Sample(const cv::Mat& bgr, Segmenter::State* state, float gain, float floor, float grow2) {
  constexpr int kStep = 4, kMargin = 16;
  Segmenter::State& s = *state;
  s.gain_cell = std::max(kStep, bgr.cols / kGainCellsAcross / kStep * kStep);
  s.cells_x = (bgr.cols + s.gain_cell - 1) / s.gain_cell;
  s.cells_y = (bgr.rows + s.gain_cell - 1) / s.gain_cell;
  const size_t cells = static_cast<size_t>(s.cells_x) * static_cast<size_t>(s.cells_y);
  s.cell_f.assign(cells, 0.0);
  s.cell_m.assign(cells, 0.0);
  s.cell_n.assign(cells, 0);
  s.cell_gain.resize(cells);
  s.cell_tmp.resize(cells);
  s.cell_row.resize(static_cast<size_t>(s.cells_x));
  // Away from the person and the shadow about them: the last silhouette's box, widened.
  cv::Rect away;
  if (s.has_previous && !s.previous_box.empty()) {
    const cv::Rect& b = s.previous_box;
    const int gx = b.height / 3, gy = b.height / 8;
    away = cv::Rect(b.x - gx, b.y - gy, b.width + 2 * gx, b.height + 2 * gy);
  }
  // Before a silhouette is known, where the person is is not: no local gain.
  for (int y = kStep / 2; y < bgr.rows && s.has_previous; y += kStep) {
    const uint8_t* f = bgr.ptr<uint8_t>(y);
    const uint8_t* m = s.background8.ptr<uint8_t>(y);
    const size_t row = static_cast<size_t>(y / s.gain_cell) * static_cast<size_t>(s.cells_x);
    const bool row_near = y >= away.y && y < away.y + away.height;
    for (int x = kStep / 2; x < bgr.cols; x += kStep) {
      if (row_near && x >= away.x && x < away.x + away.width) continue;
      const int a = f[3 * x], b = f[3 * x + 1], c = f[3 * x + 2];
      if (static_cast<float>(std::max({a, b, c})) >= kSaturated) continue;
      // A ratio beyond the local gain's range is no lighting: a limb away from the last box,
      // or the whole person after a jump (their colour made the cells about them 1.3).
      const float sf = static_cast<float>(a + b + c), sm = gain * static_cast<float>(m[3 * x] + m[3 * x + 1] + m[3 * x + 2]);
      if (sf > kMaxLocalGain * sm || sf * kMaxLocalGain < sm) continue;
      const size_t cell = row + static_cast<size_t>(x / s.gain_cell);
      s.cell_f[cell] += static_cast<double>(sf);
      s.cell_m[cell] += static_cast<double>(sm);
      ++s.cell_n[cell];
    }
  }
  LocalGain(&s);
  s.grid.clear();
  s.samples.clear();
  s.gain_row.resize(static_cast<size_t>(bgr.cols));
  for (int y = kStep / 2; y < bgr.rows; y += kStep) {
    const uint8_t* f = bgr.ptr<uint8_t>(y);
    const uint8_t* m = s.background8.ptr<uint8_t>(y);
    const uint8_t* prev = s.has_previous ? s.previous.ptr<uint8_t>(y) : nullptr;
    GainRow(&s, gain, y, 0, bgr.cols, s.gain_row.data());
    for (int x = kStep / 2; x < bgr.cols; x += kStep) {
      const float g = s.gain_row[static_cast<size_t>(x)];
      float d = 0;
      for (int ch = 0; ch < 3; ++ch) {
        d = std::max(d, std::abs(static_cast<float>(f[3 * x + ch]) - g * static_cast<float>(m[3 * x + ch])));
      }
      s.grid.push_back(d);
      if (prev == nullptr || !prev[x]) s.samples.push_back(d);
    }
  }
  s.noise_sigma = floor;
  if (!s.samples.empty()) {
    const auto mid = s.samples.begin() + static_cast<long>(s.samples.size() / 2);
    std::nth_element(s.samples.begin(), mid, s.samples.end());
    s.noise_sigma = std::max(floor, *mid / kNoiseOfMedian);
  }
  // Where the person can be: the cells whose hits stand out of the noise's, either by their
  // number (a camouflaged limb passes half the growth threshold at most of its pixels) or by two
  // clear ones (above the growth threshold itself); then the box of those cells' hits. A box of
  // every hit was the whole frame under noise of 2 grey levels (a grid pixel passes by chance
  // 1 - (1 - 0.0238)^3 = 7 % of the time), so every pixel was decided. The noise's rate is the
  // Gaussian one or the median cell's, whichever is higher (a codec's blocks are heavier-tailed).
  const float noise2 = s.noise_sigma * s.noise_sigma, k2 = 0.5f * grow2;
  s.cell_hits.assign(cells, 0);
  s.cell_clear.assign(cells, 0);
  s.cell_points.assign(cells, 0);
  size_t i = 0;
  for (int y = kStep / 2; y < bgr.rows; y += kStep) {
    const float* x2 = s.excess.ptr<float>(y);
    const size_t row = static_cast<size_t>(y / s.gain_cell) * static_cast<size_t>(s.cells_x);
    for (int x = kStep / 2; x < bgr.cols; x += kStep, ++i) {
      const size_t cell = row + static_cast<size_t>(x / s.gain_cell);
      ++s.cell_points[cell];
      const float d2 = s.grid[i] * s.grid[i], dev2 = noise2 + x2[x];
      if (d2 <= k2 * dev2) continue;
      ++s.cell_hits[cell];
      if (d2 > grow2 * dev2) ++s.cell_clear[cell];
    }
  }
  const double one = std::erf(std::sqrt(0.5 * static_cast<double>(k2)));  // P(|z| < t), t^2 = k2
  double rate = 1 - one * one * one;
  s.samples.clear();
  for (size_t c = 0; c < cells; ++c) {
    if (s.cell_points[c] >= 8) s.samples.push_back(static_cast<float>(s.cell_hits[c]) / static_cast<float>(s.cell_points[c]));
  }
  if (!s.samples.empty()) {
    const auto mid = s.samples.begin() + static_cast<long>(s.samples.size() / 2);
    std::nth_element(s.samples.begin(), mid, s.samples.end());
    rate = std::min(0.5, std::max(rate, static_cast<double>(*mid)));
  }
  for (size_t c = 0; c < cells; ++c) {
    const double n = s.cell_points[c];
    const double most = n * rate + kHitSigmas * std::sqrt(n * rate * (1 - rate));
    s.cell_tmp[c] = s.cell_clear[c] >= 2 || s.cell_hits[c] > most ? 1.f : 0.f;
  }
  int x0 = bgr.cols, y0 = bgr.rows, x1 = -1, y1 = -1;
  i = 0;
  for (int y = kStep / 2; y < bgr.rows; y += kStep) {
    const float* x2 = s.excess.ptr<float>(y);
    const size_t row = static_cast<size_t>(y / s.gain_cell) * static_cast<size_t>(s.cells_x);
    for (int x = kStep / 2; x < bgr.cols; x += kStep, ++i) {
      if (s.cell_tmp[row + static_cast<size_t>(x / s.gain_cell)] == 0.f) continue;
      if (s.grid[i] * s.grid[i] <= k2 * (noise2 + x2[x])) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  cv::Rect r;
  if (x1 >= 0) r = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  if (s.has_previous && !s.previous_box.empty()) r = r.empty() ? s.previous_box : (r | s.previous_box);
  if (r.empty()) return r;
  return cv::Rect(r.x - kMargin, r.y - kMargin, r.width + 2 * kMargin, r.height + 2 * kMargin) & cv::Rect(cv::Point(0, 0), s.size);
}

// Shadow on the floor, among the person pixels of `raw` (CV_8UC1): darker than the model by a
// ratio in [min_ratio, max_ratio] with the same chromaticity, and, to seed a shadow, the model's
// texture kept at the pixel: the frame's luma gradient is the model's scaled by the ratio (a
// garment hides the floor's texture, a patterned one adds its own). Where the model is plain
// that cannot tell a shadow from a plain garment of the floor's colour, shaded; there a seed is
// sought only where cast shadows lie, about the feet: the bottom of the last silhouette. Seeds
// that survive an opening (a pixel matching by chance seeds nothing) grow by a penumbra's width
// into dark pixels, not further, or a garment of the floor's colour beside them would follow.
long RemoveShadows(const cv::Mat& bgr, const SegmentOptions& options, float global_gain, cv::Rect roi, Segmenter::State* state,
                   cv::Mat* raw, cv::Mat* shadowed) {
  Segmenter::State& s = *state;
  const ShadowOptions& so = options.shadow;
  const int w = bgr.cols, h = bgr.rows;
  s.dark.create(bgr.size(), CV_8UC1);
  s.shadow.create(bgr.size(), CV_8UC1);
  s.dark_ratio.create(bgr.size(), CV_32FC1);
  ClearRect(&s.dark, roi);
  ClearRect(&s.shadow, roi);
  const float lo = static_cast<float>(so.min_ratio), hi = static_cast<float>(so.max_ratio);
  const float penumbra_hi = std::min(0.98f, hi + 0.5f * (1.f - hi));  // a penumbra is lighter than the core
  const float chroma = static_cast<float>(so.max_chroma_change);
  // The first frame has no silhouette yet: its own change, shadow included, stands in.
  const cv::Rect person = s.has_previous && !s.previous_box.empty() ? s.previous_box : cv::boundingRect(*raw);
  const int plain_from_y = person.y + person.height - static_cast<int>(options.gauss.shadow_band * static_cast<double>(person.height));
  // Luma gradients by central differences: the noise of one difference is about 0.86 of the
  // sensor's (luma (B + 2G + R) / 4 has 0.61 of it, times sqrt 2), of the two summed about 1.4.
  const float texture_tol = static_cast<float>(options.gauss.shadow_texture_sigmas) * 1.4f * s.noise_sigma;
  const float textured = 4.f * s.noise_sigma;
  const float plain_lo = static_cast<float>(options.gauss.shadow_plain_min_ratio);
  const float plain_hi = static_cast<float>(options.gauss.shadow_plain_max_ratio);
  for (int y = std::max(1, roi.y); y < std::min(h - 1, roi.y + roi.height); ++y) {
    const uint8_t* f = bgr.ptr<uint8_t>(y);
    const uint8_t* g = s.background8.ptr<uint8_t>(y);
    const uint8_t* m = raw->ptr<uint8_t>(y);
    const float* lf = s.luma.ptr<float>(y);
    const float* lfu = s.luma.ptr<float>(y - 1);
    const float* lfd = s.luma.ptr<float>(y + 1);
    const float* lb = s.luma_bg.ptr<float>(y);
    const float* lbu = s.luma_bg.ptr<float>(y - 1);
    const float* lbd = s.luma_bg.ptr<float>(y + 1);
    uint8_t* d = s.dark.ptr<uint8_t>(y);
    float* dr = s.dark_ratio.ptr<float>(y);
    uint8_t* seed = s.shadow.ptr<uint8_t>(y);
    float* gains = s.gain_row.data();
    GainRow(&s, global_gain, y, roi.x, roi.x + roi.width, gains);
    for (int x = std::max(1, roi.x); x < std::min(w - 1, roi.x + roi.width); ++x) {
      if (!m[x]) continue;
      const float gain = gains[x];
      const float fb = f[3 * x], fg = f[3 * x + 1], fr = f[3 * x + 2];
      const float bb = gain * static_cast<float>(g[3 * x]), bg = gain * static_cast<float>(g[3 * x + 1]);
      const float br = gain * static_cast<float>(g[3 * x + 2]);
      const float sf = fb + fg + fr, sb = bb + bg + br;
      // Ratio and chromaticity without a division, most person pixels failing the first test.
      if (sb < 30.f || sf < 3.f || sf < lo * sb || sf > penumbra_hi * sb) continue;
      const float c = std::max({std::abs(fb * sb - bb * sf), std::abs(fg * sb - bg * sf), std::abs(fr * sb - br * sf)});
      if (c > chroma * sf * sb) continue;
      const float ratio = sf / sb;
      d[x] = 255;
      dr[x] = ratio;
      if (ratio > hi) continue;
      const float mgx = gain * (lb[x + 1] - lb[x - 1]), mgy = gain * (lbd[x] - lbu[x]);
      const float residual = std::abs(lf[x + 1] - lf[x - 1] - ratio * mgx) + std::abs(lfd[x] - lfu[x] - ratio * mgy);
      const float model_texture = std::abs(mgx) + std::abs(mgy);
      const bool kept = residual <= texture_tol + 0.1f * model_texture;
      // Texture kept says something only where losing it would fail the test: a plain patch
      // (no gradient) leaves a residual of ratio x the model's, which must be well past the
      // tolerance (else dark plain shoes on a faintly striped floor seeded shadows).
      const bool telling = model_texture > textured && model_texture * (ratio - 0.1f) > 1.5f * texture_tol;
      seed[x] = kept && (telling || (y >= plain_from_y && ratio >= plain_lo && ratio <= plain_hi)) ? 255 : 0;
    }
  }
  cv::Rect box = GrownBox(s.dark(roi), 1 + kPenumbraPx);
  box = (box + roi.tl()) & roi;
  if (box.empty()) return 0;
  cv::Mat seed_box = s.shadow(box);
  ErodeRect(seed_box, 1, &s.morph_scratch);
  DilateRect(seed_box, 1, &s.morph_scratch);
  // The opened seeds, restricted to dark pixels, grow one pixel a pass into dark pixels within
  // kPenumbraStep of a 4-neighbour's ratio grown before this pass (pass k marks its pixels k).
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uint8_t* d = s.dark.ptr<uint8_t>(y);
    uint8_t* g = s.shadow.ptr<uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) g[x] = g[x] && d[x] ? 255 : 0;
  }
  for (uint8_t pass = 1; pass <= kPenumbraPx; ++pass) {
    for (int y = box.y; y < box.y + box.height; ++y) {
      const uint8_t* d = s.dark.ptr<uint8_t>(y);
      const float* dr = s.dark_ratio.ptr<float>(y);
      uint8_t* g = s.shadow.ptr<uint8_t>(y);
      const uint8_t* gu = y > box.y ? s.shadow.ptr<uint8_t>(y - 1) : nullptr;
      const uint8_t* gd = y + 1 < box.y + box.height ? s.shadow.ptr<uint8_t>(y + 1) : nullptr;
      const float* ru = y > box.y ? s.dark_ratio.ptr<float>(y - 1) : nullptr;
      const float* rd = y + 1 < box.y + box.height ? s.dark_ratio.ptr<float>(y + 1) : nullptr;
      for (int x = box.x; x < box.x + box.width; ++x) {
        if (g[x] || !d[x]) continue;
        const float r = dr[x];
        auto near = [pass, r](uint8_t v, float nr) { return v != 0 && v != pass && std::abs(nr - r) <= kPenumbraStep; };
        const bool joins = (x > box.x && near(g[x - 1], dr[x - 1])) || (x + 1 < box.x + box.width && near(g[x + 1], dr[x + 1])) ||
                           (gu != nullptr && near(gu[x], ru[x])) || (gd != nullptr && near(gd[x], rd[x]));
        if (joins) g[x] = pass;
      }
    }
  }
  // A cast shadow fades into the lit floor (its rim, where the change or the growth ends, is
  // barely darker), a dark shoe or trouser hem of the floor's colour ends in a step: a component
  // with too little soft rim, or with no rim (shading inside the silhouette), is the person's.
  struct Rim {
    const cv::Mat* raw;
    const cv::Mat* dark;
    const cv::Mat* shadow;
    const cv::Mat* ratio;
    cv::Point at;
    // Outside the shadow toward the floor: a pixel of no change, or a dark one the growth did
    // not reach (the rest of a penumbra).
    bool Outward(int y, int x) const {
      return !raw->at<uint8_t>(y, x) || (dark->at<uint8_t>(y, x) && !shadow->at<uint8_t>(y, x));
    }
    bool Is(int y, int x) const {  // image coordinates; (y, x) is a shadow pixel
      const int h = raw->rows, w = raw->cols;
      return (x > 0 && Outward(y, x - 1)) || (x + 1 < w && Outward(y, x + 1)) || (y > 0 && Outward(y - 1, x)) ||
             (y + 1 < h && Outward(y + 1, x));
    }
  };
  const Rim rim{raw, &s.dark, &s.shadow, &s.dark_ratio, box.tl()};
  // Per component: its rim pixels, those soft (ratio kShadowRim or lighter), and, for the
  // texture test, its pixels' count and sums of ratio, ratio^2, model luma and luma^2.
  enum { kRim, kSoft, kN, kR, kR2, kM, kM2, kSums };
  const cv::Mat* model_luma = &s.luma_bg;
  const RunSums add = [r = &rim, model_luma](int y, int x0, int x1, double* sums) {
    const int iy = y + r->at.y;
    const float* q = r->ratio->ptr<float>(iy);
    const float* m = model_luma->ptr<float>(iy);
    for (int x = x0 + r->at.x; x < x1 + r->at.x; ++x) {
      if (r->Is(iy, x)) {
        sums[kRim] += 1;
        sums[kSoft] += q[x] >= kShadowRim ? 1 : 0;
      }
      sums[kN] += 1;
      const double ratio = static_cast<double>(q[x]), lm = static_cast<double>(m[x]);
      sums[kR] += ratio;
      sums[kR2] += ratio * ratio;
      sums[kM] += lm;
      sums[kM2] += lm * lm;
    }
  };
  // A hard-edged shadow (a small or distant light) ends in a step too, but where the floor has
  // a texture, a shadow darkens it by one ratio: the ratio varies far less than the floor does.
  // A shoe or a hem hides the floor: its ratio follows the floor's texture inverted, or its own
  // (bench/segmentation_hard's feet: the ratio's variation 1.5-10 times the floor's; a cast
  // shadow's on bench/segmentation 0.13 times). A shoe of the floor's colour and the shadow's
  // darkness that stands in the shadow joins its component and goes with it (the floor's
  // edges it hides did not tell: the per-pixel texture test fails as often at the shadow's
  // own step).
  const double noise = s.noise_sigma;
  const auto keep = [noise](const double* sums) {
    if (sums[kRim] <= 0) return false;  // shading inside the silhouette: the person's
    if (sums[kSoft] >= kShadowSoftRim * sums[kRim]) return true;
    const double n = sums[kN];
    if (n < kTextureTestMinPixels) return false;
    const double mean_r = sums[kR] / n, mean_m = sums[kM] / n;
    const double var_r = std::max(0.0, sums[kR2] / n - mean_r * mean_r);
    const double var_m = std::max(0.0, sums[kM2] / n - mean_m * mean_m);
    // The floor's texture must stand well out of the noise, and the ratio's variation, less
    // the noise's share (of a ratio of channel sums: about 0.58 noise / luma), stay within
    // kTextureRatioShare of the floor's relative variation.
    if (mean_m <= 0 || var_m < 9 * noise * noise || var_m < kTextureMinCv * kTextureMinCv * mean_m * mean_m) return false;
    const double noise_r = 0.58 * noise / mean_m * 2;
    const double share = kTextureRatioShare * mean_r / mean_m;
    return var_r <= share * share * var_m + noise_r * noise_r;
  };
  cv::Mat grown_box = s.shadow(box);
  s.labeller.KeepIf(grown_box, kSums, add, keep);
  long shadows = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uint8_t* grown = s.shadow.ptr<uint8_t>(y);
    uint8_t* m = raw->ptr<uint8_t>(y);
    uint8_t* st = s.strong.ptr<uint8_t>(y);
    uint8_t* sh = shadowed != nullptr ? shadowed->ptr<uint8_t>(y) : nullptr;
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!grown[x]) continue;
      m[x] = 0;
      st[x] = 0;
      if (sh != nullptr) sh[x] = 255;
      ++shadows;
    }
  }
  return shadows;
}

}  // namespace

void GaussReset(const GaussOptions& options, Segmenter::State* state) {
  Segmenter::State& s = *state;
  s.lo8.create(s.size, CV_8UC3);
  s.hi8.create(s.size, CV_8UC3);
  s.excess.create(s.size, CV_32FC1);
  Bounds(s.background8, static_cast<float>(options.shake_tolerance), 0, s.size.height, &s.lo8, &s.hi8,
         static_cast<float>(options.edge_spread), &s.excess, &s.bytes_scratch);
  s.luma_bg.create(s.size, CV_32FC1);
  for (int y = 0; y < s.size.height; ++y) LumaRow(s.background8.ptr<uint8_t>(y), s.size.width, s.luma_bg.ptr<float>(y));
  s.previous.create(s.size, CV_8UC1);
  ClearMat(&s.previous);
  s.has_previous = false;
  s.adapt_phase = 0;
}

void GaussDecide(const cv::Mat& bgr, const SegmentOptions& options, float gain, cv::Mat* shadowed, Segmenter::State* state,
                 cv::Mat* raw, FrameReport* report) {
  Segmenter::State& s = *state;
  const GaussOptions& go = options.gauss;
  const float grow2 = static_cast<float>(go.grow_sigmas * go.grow_sigmas);
  const cv::Rect roi = Sample(bgr, &s, gain, static_cast<float>(go.min_noise), grow2);
  report->noise_sigma = s.noise_sigma;
  report->decided = roi;
  s.luma.create(s.size, CV_32FC1);
  s.evidence.create(s.size, CV_32FC1);
  s.smooth.create(s.size, CV_32FC1);
  s.strong.create(s.size, CV_8UC1);
  ClearMat(raw);
  const float noise2 = s.noise_sigma * s.noise_sigma;
  if (roi.empty()) return;
  // Luma one pixel beyond the region, for the gradients at its edge.
  const cv::Rect wide = cv::Rect(roi.x - 1, roi.y - 1, roi.width + 2, roi.height + 2) & cv::Rect(cv::Point(0, 0), s.size);
  for (int y = wide.y; y < wide.y + wide.height; ++y) {
    LumaRow(bgr.ptr<uint8_t>(y) + 3 * wide.x, wide.width, s.luma.ptr<float>(y) + wide.x);
  }
  s.channel_row.resize(3 * static_cast<size_t>(s.size.width));
  s.gain_row3.resize(3 * static_cast<size_t>(s.size.width));
  float* gains = s.gain_row.data();
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const int o = 3 * roi.x;
    GainRow(&s, gain, y, roi.x, roi.x + roi.width, gains);
    ColourRow(bgr.ptr<uint8_t>(y) + o, s.lo8.ptr<uint8_t>(y) + o, s.hi8.ptr<uint8_t>(y) + o, gains + roi.x, roi.width,
              s.gain_row3.data(), s.channel_row.data(), s.evidence.ptr<float>(y) + roi.x);
  }
  BoxMean3(s.evidence, roi, &s.smooth, &s.box_scratch);
  const float tw = static_cast<float>(go.texture_weight);
  s.texture_row.resize(static_cast<size_t>(s.size.width));
  float* texture = s.texture_row.data();
  const float seed2 = static_cast<float>(go.seed_sigmas * go.seed_sigmas);
  const float prior2 = static_cast<float>(go.prior_sigmas * go.prior_sigmas);
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    GainRow(&s, gain, y, wide.x, wide.x + wide.width, gains);
    TextureRow(s.luma, s.luma_bg, gains, tw, y, wide.x, wide.x + wide.width, texture);
    const int x = roi.x;
    ClassifyRow(s.evidence.ptr<float>(y) + x, s.smooth.ptr<float>(y) + x, texture + x, s.excess.ptr<float>(y) + x,
                s.previous.ptr<uint8_t>(y) + x, noise2, seed2, grow2, prior2, kOwnShare2, roi.width, raw->ptr<uint8_t>(y) + x,
                s.strong.ptr<uint8_t>(y) + x);
  }
  if (options.shadow.enabled) report->shadow_pixels = RemoveShadows(bgr, options, gain, roi, &s, raw, shadowed);
  cv::Mat weak_roi = (*raw)(roi);
  s.labeller.KeepSeeded(weak_roi, s.strong(roi));
}

double GaussEvidenceSum(const Segmenter::State& s, int y, int x0, int x1) {
  // The growth's evidence (the smaller of a pixel's change and its 3x3 mean): the mean alone
  // would carry the legs' edges into the narrow background between them.
  const float* own = s.evidence.ptr<float>(y);
  const float* mean = s.smooth.ptr<float>(y);
  const float* x2 = s.excess.ptr<float>(y);
  const float noise2 = s.noise_sigma * s.noise_sigma;
  double sum = 0;
  for (int x = x0; x < x1; ++x) sum += static_cast<double>(std::min(own[x], mean[x]) / std::sqrt(noise2 + x2[x]));
  return sum;
}

void GaussRemember(const cv::Mat& mask, const GaussOptions& options, Segmenter::State* state) {
  Segmenter::State& s = *state;
  // Grown only about the silhouette: elsewhere the mask is empty.
  const cv::Rect old = s.has_previous ? GrownBox(s.previous, 0) : cv::Rect();
  if (!old.empty()) ClearRect(&s.previous, old);
  s.previous_box = cv::boundingRect(mask);
  s.has_previous = true;
  if (s.previous_box.empty()) return;
  const int r = options.prior_radius_px;
  const cv::Rect grown = cv::Rect(s.previous_box.x - r, s.previous_box.y - r, s.previous_box.width + 2 * r,
                                  s.previous_box.height + 2 * r) & cv::Rect(cv::Point(0, 0), s.size);
  mask(grown).copyTo(s.previous(grown));
  cv::Mat roi = s.previous(grown);
  DilateRect(roi, r, &s.morph_scratch);
}

void GaussAdapt(const cv::Mat& bgr, const cv::Mat& near, const GaussOptions& options, float gain, float rate,
                Segmenter::State* state) {
  // A quarter of the rows per step, in turn (the mean itself adapts everywhere, AdaptRow): the
  // deviation and the model's range and luma follow the slow changes a step later.
  Segmenter::State& s = *state;
  const float noise2 = s.noise_sigma * s.noise_sigma;
  const int w = s.size.width, h = s.size.height;
  std::vector<float>& row = s.texture_row;
  row.resize(static_cast<size_t>(w));
  s.channel_row.resize(3 * static_cast<size_t>(w));
  s.gain_row3.resize(3 * static_cast<size_t>(w));
  s.gain_row.resize(static_cast<size_t>(w));
  s.adapt_phase = (s.adapt_phase + 1) % kAdaptRowGroups;
  for (int y = s.adapt_phase; y < h; y += kAdaptRowGroups) {
    GainRow(&s, gain, y, 0, w, s.gain_row.data());
    ColourRow(bgr.ptr<uint8_t>(y), s.lo8.ptr<uint8_t>(y), s.hi8.ptr<uint8_t>(y), s.gain_row.data(), w, s.gain_row3.data(),
              s.channel_row.data(), row.data());
    const uint8_t* n = near.ptr<uint8_t>(y);
    float* e = s.excess.ptr<float>(y);
    const float r = kAdaptRowGroups * rate;
    for (int x = 0; x < w; ++x) {
      if (!n[x]) e[x] += std::min(1.f, r) * (std::max(0.f, row[static_cast<size_t>(x)] * row[static_cast<size_t>(x)] - noise2) - e[x]);
    }
    Bounds(s.background8, static_cast<float>(options.shake_tolerance), y, y + 1, &s.lo8, &s.hi8, 0, nullptr, &s.bytes_scratch);
    LumaRow(s.background8.ptr<uint8_t>(y), w, s.luma_bg.ptr<float>(y));
  }
}

}  // namespace geomocap::segment::detail
