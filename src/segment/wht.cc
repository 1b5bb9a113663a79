// kWht: 4x4 Walsh-Hadamard blocks of the frame against the background (thesis 2.2, Fig. 2.2),
// then the pixels of the silhouette's border blocks one by one.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "segmenter_impl.h"

namespace geomocap::segment {
namespace {

using detail::kBlock;
// One 4-point Hadamard butterfly in natural order: (a+b+c+d, a-b+c-d, a+b-c-d, a-b-c+d).
inline void Butterfly(float a, float b, float c, float d, float* o0, float* o1, float* o2, float* o3) {
  const float s0 = a + b, s1 = a - b, s2 = c + d, s3 = c - d;
  *o0 = s0 + s2;
  *o1 = s1 + s3;
  *o2 = s0 - s2;
  *o3 = s1 - s3;
}

// The unscaled 4x4 transform (4 x Wht4x4) of the three channels of a block of an interleaved
// BGR image, in one pass over its 48 bytes: out[ch * 16 + k].
inline void BlockWht3(const uint8_t* top_left, size_t step, float* out) {
  float rows[48];
  for (size_t r = 0; r < 4; ++r) {
    const uint8_t* q = top_left + r * step;
    for (size_t ch = 0; ch < 3; ++ch) {
      float* o = rows + ch * 16 + r * 4;
      Butterfly(q[ch], q[3 + ch], q[6 + ch], q[9 + ch], o, o + 1, o + 2, o + 3);
    }
  }
  for (size_t ch = 0; ch < 3; ++ch) {
    const float* in = rows + ch * 16;
    float* o = out + ch * 16;
    for (size_t c = 0; c < 4; ++c) Butterfly(in[c], in[4 + c], in[8 + c], in[12 + c], o + c, o + 4 + c, o + 8 + c, o + 12 + c);
  }
}


size_t BlockIndex(const Segmenter::State& s, int bx, int by) {
  return static_cast<size_t>(by) * static_cast<size_t>(s.blocks_x) + static_cast<size_t>(bx);
}


// The vertical half of the 4x4 transform of the difference frame - gain x background, over n
// values of four rows (separate arrays: the vectoriser must know they do not overlap).
GEOMOCAP_VECTOR_CLONES void VerticalButterflies(const uint8_t* __restrict f0, const uint8_t* __restrict f1,
                                                const uint8_t* __restrict f2, const uint8_t* __restrict f3,
                                                const uint8_t* __restrict b0, const uint8_t* __restrict b1,
                                                const uint8_t* __restrict b2, const uint8_t* __restrict b3, float gain, size_t n,
                                                float* __restrict v0, float* __restrict v1, float* __restrict v2,
                                                float* __restrict v3) {
  for (size_t i = 0; i < n; ++i) {
    const float d0 = static_cast<float>(f0[i]) - gain * static_cast<float>(b0[i]);
    const float d1 = static_cast<float>(f1[i]) - gain * static_cast<float>(b1[i]);
    const float d2 = static_cast<float>(f2[i]) - gain * static_cast<float>(b2[i]);
    const float d3 = static_cast<float>(f3[i]) - gain * static_cast<float>(b3[i]);
    const float s01 = d0 + d1, t01 = d0 - d1, s23 = d2 + d3, t23 = d2 - d3;
    v0[i] = s01 + s23;
    v1[i] = t01 + t23;
    v2[i] = s01 - s23;
    v3[i] = t01 - t23;
  }
}

// Four floats as one SIMD value (GCC and Clang vector extensions: SSE / AVX / NEON registers,
// or plain scalar code where there are none).
using F4 = float __attribute__((vector_size(16)));
inline F4 Load4(const float* p) {
  F4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline F4 Abs4(F4 v) { return v < 0 ? -v : v; }

// kWht: each block's change score, the weighted sum of the magnitudes of its coefficients'
// change, unscaled (16 x 3 x the per-channel score of WhtBlockScores). The transform is linear,
// WHT(f) - g WHT(b) = WHT(f - g b), so it runs once on the difference: per block row, the
// vertical butterflies over whole rows (vectorised), then each block's horizontal butterflies.
template <class Sink>
void ForEachBlockScore(const cv::Mat& bgr, const cv::Mat& background, float gain, float dc_weight, std::vector<float>* vert,
                       Sink&& sink) {
  const int blocks_x = bgr.cols / kBlock, blocks_y = bgr.rows / kBlock;
  const size_t n = static_cast<size_t>(blocks_x) * kBlock * 3;
  vert->resize(4 * n + 1);  // + 1: the last block's last 4-lane load reaches one value past
  float* v0 = vert->data();
  float* v1 = v0 + n;
  float* v2 = v1 + n;
  float* v3 = v2 + n;
  for (int by = 0; by < blocks_y; ++by) {
    const int y = by * kBlock;
    VerticalButterflies(bgr.ptr<uint8_t>(y), bgr.ptr<uint8_t>(y + 1), bgr.ptr<uint8_t>(y + 2), bgr.ptr<uint8_t>(y + 3),
                        background.ptr<uint8_t>(y), background.ptr<uint8_t>(y + 1), background.ptr<uint8_t>(y + 2),
                        background.ptr<uint8_t>(y + 3), gain, n, v0, v1, v2, v3);
    for (int bx = 0; bx < blocks_x; ++bx) {
      // A block's 4 pixels of a row are 4 vectors of (B, G, R, next pixel's B): the butterflies
      // run on all channels at once and the fourth lane is left out of the sum.
      F4 acc = {0, 0, 0, 0};
      for (int k = 0; k < 4; ++k) {
        const float* v = (k == 0 ? v0 : k == 1 ? v1 : k == 2 ? v2 : v3) + bx * kBlock * 3;
        const F4 a = Load4(v), b = Load4(v + 3), c = Load4(v + 6), d = Load4(v + 9);
        const F4 s0 = a + b, s1 = a - b, s2 = c + d, s3 = c - d;
        acc += (k == 0 ? dc_weight : 1.f) * Abs4(s0 + s2) + Abs4(s1 + s3) + Abs4(s0 - s2) + Abs4(s1 - s3);
      }
      const float score = acc[0] + acc[1] + acc[2];
      sink(bx, by, score);
    }
  }
}

// Per block, whether any / all of its 3x3 neighbourhood (clipped at the grid's edge) is
// foreground: separable, a row pass then a column pass.
void BlockNeighbourhoods(const std::vector<uint8_t>& fg, int bw, int bh, std::vector<uint8_t>* any, std::vector<uint8_t>* all) {
  const size_t n = fg.size(), w = static_cast<size_t>(bw);
  any->resize(2 * n);  // the second half holds the row pass
  all->resize(2 * n);
  uint8_t *row_any = any->data() + n, *row_all = all->data() + n;
  for (size_t y = 0; y < static_cast<size_t>(bh); ++y) {
    const uint8_t* f = fg.data() + y * w;
    for (size_t x = 0; x < w; ++x) {
      const uint8_t l = x > 0 ? f[x - 1] : f[x], r = x + 1 < w ? f[x + 1] : f[x];
      row_any[y * w + x] = f[x] | l | r;
      row_all[y * w + x] = f[x] & l & r;
    }
  }
  for (size_t y = 0; y < static_cast<size_t>(bh); ++y) {
    const size_t up = y > 0 ? y - 1 : y, down = y + 1 < static_cast<size_t>(bh) ? y + 1 : y;
    for (size_t x = 0; x < w; ++x) {
      (*any)[y * w + x] = row_any[up * w + x] | row_any[y * w + x] | row_any[down * w + x];
      (*all)[y * w + x] = row_all[up * w + x] & row_all[y * w + x] & row_all[down * w + x];
    }
  }
}

// kWht, a foreground block: a cast shadow darkens the floor by one ratio per channel and keeps
// its texture, so the block is the background's block scaled. Clothing that is merely darker
// than the floor changes the texture: this test, not a pixel's colour, tells them apart.
bool ShadowBlock(const cv::Mat& bgr, const Segmenter::State& s, int bx, int by, float gain, float threshold,
                 const ShadowOptions& so) {
  float c[48], g[48];
  BlockWht3(bgr.ptr<uint8_t>(by * kBlock) + bx * kBlock * 3, bgr.step[0], c);
  BlockWht3(s.background8.ptr<uint8_t>(by * kBlock) + bx * kBlock * 3, s.background8.step[0], g);
  float ratio[3];
  for (int ch = 0; ch < 3; ++ch) {
    const float bdc = gain * g[ch * 16];
    ratio[ch] = bdc > 16.f ? c[ch * 16] / bdc : 0.f;
    if (ratio[ch] < static_cast<float>(so.min_ratio) || ratio[ch] > static_cast<float>(so.max_ratio)) return false;
  }
  if (std::max({ratio[0], ratio[1], ratio[2]}) - std::min({ratio[0], ratio[1], ratio[2]}) > static_cast<float>(so.max_ratio_spread)) {
    return false;
  }
  float residual = 0;
  for (int ch = 0; ch < 3; ++ch) {
    for (int k = 1; k < 16; ++k) residual += std::abs(c[ch * 16 + k] - ratio[ch] * gain * g[ch * 16 + k]);
  }
  return residual <= threshold;
}

}  // namespace

namespace detail {

void WhtDecide(const cv::Mat& bgr, const SegmentOptions& options, float gf, cv::Mat* shadowed, Segmenter::State* state,
               cv::Mat* raw_out, FrameReport* report) {
  Segmenter::State& s = *state;
  cv::Mat& raw = *raw_out;
  const int w = s.size.width, h = s.size.height;
  const ShadowOptions& so = options.shadow;
  // Coefficients are unscaled (4 x Wht4x4): 16 x the threshold on the summed score.
  const float threshold = static_cast<float>(options.wht.block_threshold * 3.0 * 16.0);
  ForEachBlockScore(bgr, s.background8, gf, static_cast<float>(options.wht.dc_weight), &s.vert,
                    [&](int bx, int by, float score) { s.block_fg[BlockIndex(s, bx, by)] = score > threshold ? 1 : 0; });
  std::fill(s.block_shadow.begin(), s.block_shadow.end(), uint8_t{0});
  std::fill(s.near_shadow.begin(), s.near_shadow.end(), uint8_t{0});
  if (so.enabled) {
    for (int by = 0; by < s.blocks_y; ++by) {
      for (int bx = 0; bx < s.blocks_x; ++bx) {
        const size_t b = BlockIndex(s, bx, by);
        if (!s.block_fg[b] || !ShadowBlock(bgr, s, bx, by, gf, threshold, so)) continue;
        s.block_fg[b] = 0;
        s.block_shadow[b] = 1;
        report->shadow_pixels += kBlock * kBlock;
        if (shadowed) {
          for (int y = by * kBlock; y < by * kBlock + kBlock; ++y) std::memset(shadowed->ptr<uint8_t>(y) + bx * kBlock, 255, kBlock);
        }
        for (int ny = std::max(0, by - 1); ny <= std::min(s.blocks_y - 1, by + 1); ++ny) {
          for (int nx = std::max(0, bx - 1); nx <= std::min(s.blocks_x - 1, bx + 1); ++nx) s.near_shadow[BlockIndex(s, nx, ny)] = 1;
        }
      }
    }
  }
  // Pixels: inside foreground blocks person, inside background blocks background, and on
  // the border (a block whose 3x3 neighbourhood holds both kinds) decided one by one.
  BlockNeighbourhoods(s.block_fg, s.blocks_x, s.blocks_y, &s.any_fg, &s.all_fg);
  const float pixel_t = static_cast<float>(options.wht.pixel_threshold);
  for (int by = 0; by < s.blocks_y; ++by) {
    const uint8_t* fg = s.block_fg.data() + BlockIndex(s, 0, by);
    for (int y = by * kBlock; y < by * kBlock + kBlock; ++y) {
      uint8_t* out = raw.ptr<uint8_t>(y);
      for (int bx = 0; bx < s.blocks_x; ++bx) {
        const uint32_t v = fg[bx] ? 0xffffffffu : 0u;  // the block's 4 pixels in one store
        std::memcpy(out + bx * kBlock, &v, sizeof v);
      }
    }
    const uint8_t* any = s.any_fg.data() + BlockIndex(s, 0, by);
    const uint8_t* all = s.all_fg.data() + BlockIndex(s, 0, by);
    for (int bx = 0; bx < s.blocks_x; ++bx) {
      if (any[bx] == all[bx]) continue;
      for (int y = by * kBlock; y < by * kBlock + kBlock; ++y) {
        PixelTest(bgr, s.background8, gf, pixel_t, y, bx * kBlock, bx * kBlock + kBlock, &raw);
      }
    }
  }
  // Columns and rows beyond the last whole block: pixel by pixel.
  for (int y = 0; y < h; ++y) {
    const int x0 = y < s.blocks_y * kBlock ? s.blocks_x * kBlock : 0;
    PixelTest(bgr, s.background8, gf, pixel_t, y, x0, w, &raw);
  }
  // The pixels of blocks next to a shadow block (the blocks themselves were decided by their
  // texture above), where the shadow's edge is.
  if (so.enabled) {
    for (int by = 0; by < s.blocks_y; ++by) {
      for (int bx = 0; bx < s.blocks_x; ++bx) {
        if (!s.near_shadow[BlockIndex(s, bx, by)]) continue;
        for (int y = by * kBlock; y < by * kBlock + kBlock; ++y) {
          report->shadow_pixels += ShadowPixels(bgr, s.background8, gf, so, y, bx * kBlock, bx * kBlock + kBlock, &raw, shadowed);
        }
      }
    }
  }
}

}  // namespace detail

Status WhtBlockScores(const cv::Mat& bgr, const cv::Mat& background, double gain, double dc_weight, cv::Mat* scores) {
  if (bgr.type() != CV_8UC3 || background.type() != CV_8UC3 || bgr.size() != background.size()) {
    return InvalidArgumentError("WhtBlockScores: expected two colour images of one size");
  }
  scores->create(bgr.rows / kBlock, bgr.cols / kBlock, CV_32FC1);
  std::vector<float> vert;
  ForEachBlockScore(bgr, background, static_cast<float>(gain), static_cast<float>(dc_weight), &vert,
                    [&](int bx, int by, float score) { scores->at<float>(by, bx) = score / (3.f * 16.f); });
  return Status::Ok();
}

void Wht4x4(const std::array<float, 16>& in, std::array<float, 16>* out) {
  float rows[16];
  for (int r = 0; r < 4; ++r) {
    Butterfly(in[static_cast<size_t>(r * 4)], in[static_cast<size_t>(r * 4 + 1)], in[static_cast<size_t>(r * 4 + 2)],
              in[static_cast<size_t>(r * 4 + 3)], &rows[r * 4], &rows[r * 4 + 1], &rows[r * 4 + 2], &rows[r * 4 + 3]);
  }
  for (int c = 0; c < 4; ++c) {
    Butterfly(rows[c], rows[4 + c], rows[8 + c], rows[12 + c], &(*out)[static_cast<size_t>(c)], &(*out)[static_cast<size_t>(4 + c)],
              &(*out)[static_cast<size_t>(8 + c)], &(*out)[static_cast<size_t>(12 + c)]);
  }
  for (float& v : *out) v *= 0.25f;
}

}  // namespace geomocap::segment
