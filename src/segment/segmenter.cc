#include "geomocap/segment/segmenter.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

namespace geomocap::segment {
namespace {

constexpr int kBlock = 4;
constexpr int kAdaptEvery = 4;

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

cv::Mat Disc(int radius) {
  // Square elements: OpenCV runs them as separable row and column passes, several times faster
  // than a disc, and at radii of 1-2 pixels the shapes hardly differ.
  return radius > 0 ? cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1)) : cv::Mat();
}

}  // namespace

std::string_view MethodName(Method m) {
  switch (m) {
    case Method::kWht: return "wht";
    case Method::kNaive: return "naive";
    case Method::kMog2: return "mog2";
    case Method::kKnn: return "knn";
  }
  return "?";
}

bool ParseMethod(std::string_view name, Method* out) {
  for (Method m : {Method::kWht, Method::kNaive, Method::kMog2, Method::kKnn}) {
    if (MethodName(m) == name) {
      *out = m;
      return true;
    }
  }
  return false;
}

bool SegmentOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (background_frames < 1 || background_frames > 1000) return fail("background_frames must be in [1, 1000]");
  if (!(adapt_rate >= 0 && adapt_rate <= 1)) return fail("adapt_rate must be in [0, 1]");
  if (!(naive_threshold > 0 && naive_threshold < 255)) return fail("naive_threshold must be in (0, 255)");
  if (!(model_learning_rate >= 0 && model_learning_rate <= 1)) return fail("model_learning_rate must be in [0, 1]");
  if (!(wht.block_threshold > 0 && std::isfinite(wht.block_threshold))) return fail("wht.block_threshold must be positive");
  if (!(wht.dc_weight >= 0 && wht.dc_weight <= 4)) return fail("wht.dc_weight must be in [0, 4]");
  if (!(wht.pixel_threshold > 0 && wht.pixel_threshold < 255)) return fail("wht.pixel_threshold must be in (0, 255)");
  if (!(shadow.min_ratio > 0 && shadow.min_ratio < shadow.max_ratio && shadow.max_ratio <= 1)) {
    return fail("shadow ratios must satisfy 0 < min_ratio < max_ratio <= 1");
  }
  if (!(shadow.max_chroma_change >= 0 && shadow.max_chroma_change < 1)) return fail("shadow.max_chroma_change must be in [0, 1)");
  if (cleanup.open_radius_px < 0 || cleanup.open_radius_px > 20 || cleanup.close_radius_px < 0 || cleanup.close_radius_px > 20) {
    return fail("cleanup radii must be in [0, 20] pixels");
  }
  if (!(cleanup.max_hole_fraction >= 0 && cleanup.max_hole_fraction < 1)) return fail("cleanup.max_hole_fraction must be in [0, 1)");
  if (!(cleanup.min_area_fraction >= 0 && cleanup.min_area_fraction < 1)) return fail("cleanup.min_area_fraction must be in [0, 1)");
  if (!(cleanup.merge_factor > 1)) return fail("cleanup.merge_factor must be above 1");
  return true;
}

struct Segmenter::State {
  cv::Size size;
  bool ready = false;
  cv::Mat background8;             // CV_8UC3
  cv::Mat background;              // CV_32FC3, adapted
  std::vector<float> bg_coeff;     // per block: 3 channels x 16 coefficients
  std::vector<float> frame_coeff;
  std::vector<uint8_t> block_fg;   // per block
  std::vector<uint8_t> block_shadow;  // per block: darkened background (kWht)
  std::vector<float> ratios;       // gain estimation
  cv::Ptr<cv::BackgroundSubtractor> model;  // kMog2, kKnn
  cv::Mat raw, tmp, labels, stats, centroids, holes, hole_labels, hole_stats, hole_centroids;
  cv::Mat open_kernel, close_kernel;
  std::vector<long> areas;         // recent blob areas (ring)
  std::vector<long> recent;        // their copy for the median
  size_t area_next = 0;
  int blocks_x = 0, blocks_y = 0;
  int adapt_countdown = 0;
};

namespace {
bool NearShadowBlock(const Segmenter::State& s, int bx, int by) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int nx = bx + dx, ny = by + dy;
      if (nx < 0 || ny < 0 || nx >= s.blocks_x || ny >= s.blocks_y) continue;
      if (s.block_shadow[static_cast<size_t>(ny) * static_cast<size_t>(s.blocks_x) + static_cast<size_t>(nx)]) return true;
    }
  }
  return false;
}
}  // namespace

Segmenter::Segmenter(const SegmentOptions& options) : options_(options), state_(std::make_unique<State>()) {
  state_->open_kernel = Disc(options.cleanup.open_radius_px);
  state_->close_kernel = Disc(options.cleanup.close_radius_px);
}
Segmenter::~Segmenter() = default;
Segmenter::Segmenter(Segmenter&&) noexcept = default;
Segmenter& Segmenter::operator=(Segmenter&&) noexcept = default;

Status Segmenter::Validate() const {
  std::string why;
  if (!options_.IsValid(&why)) return InvalidArgumentError("segmentation options: " + why);
  return Status::Ok();
}

bool Segmenter::has_background() const { return state_->ready; }
const cv::Mat& Segmenter::background() const { return state_->background8; }

Status Segmenter::SetBackground(const cv::Mat& plate) {
  if (plate.empty() || plate.type() != CV_8UC3) return InvalidArgumentError("background: expected a colour (8-bit, 3 channels) image");
  State& s = *state_;
  s.size = plate.size();
  plate.copyTo(s.background8);
  plate.convertTo(s.background, CV_32FC3);
  s.blocks_x = s.size.width / kBlock;
  s.blocks_y = s.size.height / kBlock;
  const size_t blocks = static_cast<size_t>(s.blocks_x) * static_cast<size_t>(s.blocks_y);
  s.bg_coeff.assign(blocks * 48, 0.f);
  s.frame_coeff.assign(blocks * 48, 0.f);
  s.block_fg.assign(blocks, 0);
  s.block_shadow.assign(blocks, 0);
  for (int by = 0; by < s.blocks_y; ++by) {
    for (int bx = 0; bx < s.blocks_x; ++bx) {
      const uint8_t* p = s.background8.ptr<uint8_t>(by * kBlock) + bx * kBlock * 3;
      BlockWht3(p, s.background8.step[0],
                s.bg_coeff.data() + (static_cast<size_t>(by) * static_cast<size_t>(s.blocks_x) + static_cast<size_t>(bx)) * 48);
    }
  }
  s.areas.clear();
  s.area_next = 0;
  if (options_.method == Method::kMog2) {
    s.model = cv::createBackgroundSubtractorMOG2(500, 16, true);
  } else if (options_.method == Method::kKnn) {
    s.model = cv::createBackgroundSubtractorKNN(500, 400, true);
  }
  if (s.model) {
    cv::Mat ignored;
    for (int k = 0; k < 10; ++k) s.model->apply(plate, ignored, k == 0 ? 1.0 : 0.1);
  }
  s.ready = true;
  return Status::Ok();
}

Status Segmenter::LearnBackground(const std::vector<cv::Mat>& frames) {
  if (frames.empty()) return InvalidArgumentError("background: no frame to learn from");
  const cv::Size size = frames[0].size();
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].type() != CV_8UC3 || frames[i].size() != size) {
      return InvalidArgumentError("background: frame " + std::to_string(i) + " is not a colour image of the first frame's size");
    }
  }
  // Per-pixel, per-channel median: robust to a person who moves through the learning frames.
  cv::Mat median(size, CV_8UC3);
  std::vector<uint8_t> values(frames.size());
  const size_t mid = frames.size() / 2;
  for (int y = 0; y < size.height; ++y) {
    uint8_t* out = median.ptr<uint8_t>(y);
    for (int x = 0; x < size.width * 3; ++x) {
      for (size_t i = 0; i < frames.size(); ++i) values[i] = frames[i].ptr<uint8_t>(y)[x];
      std::nth_element(values.begin(), values.begin() + static_cast<long>(mid), values.end());
      out[x] = values[mid];
    }
  }
  GEOMOCAP_RETURN_IF_ERROR(SetBackground(median));
  if (state_->model) {
    cv::Mat ignored;
    for (const cv::Mat& f : frames) state_->model->apply(f, ignored);
  }
  return Status::Ok();
}

Status Segmenter::Apply(const cv::Mat& bgr, int frame, cv::Mat* mask, FrameReport* report) {
  State& s = *state_;
  *report = FrameReport{};
  report->frame = frame;
  if (!s.ready) return InvalidArgumentError("frame " + std::to_string(frame) + ": no background model yet");
  if (bgr.type() != CV_8UC3 || bgr.size() != s.size) {
    return InvalidArgumentError("frame " + std::to_string(frame) + ": expected a " + std::to_string(s.size.width) + "x" +
                                std::to_string(s.size.height) + " colour image, got " + std::to_string(bgr.cols) + "x" +
                                std::to_string(bgr.rows) + " with " + std::to_string(bgr.channels()) + " channels");
  }
  cv::Mat& raw = s.raw;
  raw.create(s.size, CV_8UC1);
  const int w = s.size.width, h = s.size.height;
  const bool own_model = options_.method == Method::kWht || options_.method == Method::kNaive;
  double gain = 1;

  if (options_.method == Method::kWht) {
    const size_t blocks = s.block_fg.size();
    // Frame coefficients, and the lighting gain as the median ratio of block DCs.
    s.ratios.clear();
    for (int by = 0; by < s.blocks_y; ++by) {
      for (int bx = 0; bx < s.blocks_x; ++bx) {
        const size_t b = static_cast<size_t>(by) * static_cast<size_t>(s.blocks_x) + static_cast<size_t>(bx);
        float* c = s.frame_coeff.data() + b * 48;
        BlockWht3(bgr.ptr<uint8_t>(by * kBlock) + bx * kBlock * 3, bgr.step[0], c);
        const float dc_f = c[0] + c[16] + c[32];
        const float* g = s.bg_coeff.data() + b * 48;
        const float dc_b = g[0] + g[16] + g[32];
        if (options_.compensate_gain && dc_b > 8.f) s.ratios.push_back(dc_f / dc_b);
      }
    }
    if (options_.compensate_gain && !s.ratios.empty()) {
      const auto mid = s.ratios.begin() + static_cast<long>(s.ratios.size() / 2);
      std::nth_element(s.ratios.begin(), mid, s.ratios.end());
      gain = std::clamp(static_cast<double>(*mid), 0.5, 2.0);
    }
    const float gf = static_cast<float>(gain);
    const float dc_w = static_cast<float>(options_.wht.dc_weight);
    // Coefficients are unscaled (4 x Wht4x4): 16 x the threshold on the summed score.
    const float threshold = static_cast<float>(options_.wht.block_threshold * 3.0 * 16.0);
    std::fill(s.block_shadow.begin(), s.block_shadow.end(), uint8_t{0});
    for (size_t b = 0; b < blocks; ++b) {
      const float* c = s.frame_coeff.data() + b * 48;
      const float* g = s.bg_coeff.data() + b * 48;
      float score = 0;
      for (int ch = 0; ch < 3; ++ch) {
        const float* cc = c + ch * 16;
        const float* gg = g + ch * 16;
        score += dc_w * std::abs(cc[0] - gf * gg[0]);
        for (int k = 1; k < 16; ++k) score += std::abs(cc[k] - gf * gg[k]);
      }
      s.block_fg[b] = score > threshold ? 1 : 0;
      if (s.block_fg[b] && options_.shadow.enabled) {
        // A cast shadow darkens the floor by one ratio per channel and keeps its texture: the
        // block is the background's block scaled. Clothing that is merely darker than the
        // floor changes the texture, so this test, not a pixel's colour, tells them apart.
        float ratio[3];
        bool dark = true;
        for (int ch = 0; ch < 3 && dark; ++ch) {
          const float bdc = gf * g[ch * 16];
          ratio[ch] = bdc > 16.f ? c[ch * 16] / bdc : 0.f;
          dark = ratio[ch] >= static_cast<float>(options_.shadow.min_ratio) && ratio[ch] <= static_cast<float>(options_.shadow.max_ratio);
        }
        if (dark && std::max({ratio[0], ratio[1], ratio[2]}) - std::min({ratio[0], ratio[1], ratio[2]}) <=
                        static_cast<float>(options_.shadow.max_ratio_spread)) {
          float residual = 0;
          for (int ch = 0; ch < 3; ++ch) {
            for (int k = 1; k < 16; ++k) residual += std::abs(c[ch * 16 + k] - ratio[ch] * gf * g[ch * 16 + k]);
          }
          if (residual <= threshold) {
            s.block_fg[b] = 0;
            s.block_shadow[b] = 1;
            report->shadow_pixels += kBlock * kBlock;
          }
        }
      }
    }
    // Pixels: inside foreground blocks person, inside background blocks background, and on
    // the border (a block with a neighbour of the other kind) decided one by one.
    const float pixel_t = static_cast<float>(options_.wht.pixel_threshold);
    raw.setTo(0);
    for (int by = 0; by < s.blocks_y; ++by) {
      for (int bx = 0; bx < s.blocks_x; ++bx) {
        const uint8_t fg = s.block_fg[static_cast<size_t>(by) * static_cast<size_t>(s.blocks_x) + static_cast<size_t>(bx)];
        bool border = false;
        for (int dy = -1; dy <= 1 && !border; ++dy) {
          for (int dx = -1; dx <= 1 && !border; ++dx) {
            const int nx = bx + dx, ny = by + dy;
            if (nx < 0 || ny < 0 || nx >= s.blocks_x || ny >= s.blocks_y) continue;
            border = s.block_fg[static_cast<size_t>(ny) * static_cast<size_t>(s.blocks_x) + static_cast<size_t>(nx)] != fg;
          }
        }
        for (int y = by * kBlock; y < by * kBlock + kBlock; ++y) {
          uint8_t* out = raw.ptr<uint8_t>(y) + bx * kBlock;
          if (!border) {
            if (fg) std::fill(out, out + kBlock, uint8_t{255});
            continue;
          }
          const uint8_t* f = bgr.ptr<uint8_t>(y) + bx * kBlock * 3;
          const float* g = s.background.ptr<float>(y) + bx * kBlock * 3;
          for (int x = 0; x < kBlock; ++x) {
            float d = 0;
            for (int ch = 0; ch < 3; ++ch) d = std::max(d, std::abs(static_cast<float>(f[x * 3 + ch]) - gf * g[x * 3 + ch]));
            out[x] = d > pixel_t ? 255 : 0;
          }
        }
      }
    }
    // Columns and rows beyond the last whole block: pixel by pixel.
    for (int y = 0; y < h; ++y) {
      const int x0 = y < s.blocks_y * kBlock ? s.blocks_x * kBlock : 0;
      const uint8_t* f = bgr.ptr<uint8_t>(y);
      const float* g = s.background.ptr<float>(y);
      uint8_t* out = raw.ptr<uint8_t>(y);
      for (int x = x0; x < w; ++x) {
        float d = 0;
        for (int ch = 0; ch < 3; ++ch) d = std::max(d, std::abs(static_cast<float>(f[x * 3 + ch]) - gf * g[x * 3 + ch]));
        out[x] = d > pixel_t ? 255 : 0;
      }
    }
  } else if (options_.method == Method::kNaive) {
    // Gain from the mean brightness ratio of the whole frame (the naive method's only help).
    if (options_.compensate_gain) {
      const cv::Scalar mf = cv::mean(bgr), mb = cv::mean(s.background);
      const double sf = mf[0] + mf[1] + mf[2], sb = mb[0] + mb[1] + mb[2];
      if (sb > 1) gain = std::clamp(sf / sb, 0.5, 2.0);
    }
    const float gf = static_cast<float>(gain), t = static_cast<float>(options_.naive_threshold);
    for (int y = 0; y < h; ++y) {
      const uint8_t* f = bgr.ptr<uint8_t>(y);
      const float* g = s.background.ptr<float>(y);
      uint8_t* out = raw.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        float d = 0;
        for (int ch = 0; ch < 3; ++ch) d = std::max(d, std::abs(static_cast<float>(f[x * 3 + ch]) - gf * g[x * 3 + ch]));
        out[x] = d > t ? 255 : 0;
      }
    }
  } else {
    // A fixed, slow rate: the automatic one (1 / frames seen) is fast right after training and
    // absorbs a person who moves slowly.
    s.model->apply(bgr, raw, options_.model_learning_rate);
    // MOG2 and KNN mark shadows 127: background when suppressing, person otherwise.
    long shadows = 0;
    for (int y = 0; y < h; ++y) {
      uint8_t* m = raw.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        if (m[x] == 127) ++shadows;
        m[x] = m[x] == 255 || (m[x] == 127 && !options_.shadow.enabled) ? 255 : 0;
      }
    }
    if (options_.shadow.enabled) report->shadow_pixels = shadows;
  }
  report->gain = gain;

  // kNaive: every foreground pixel; kWht: the pixels of border blocks next to a shadow block
  // (the blocks themselves were decided by their texture above), where the shadow's edge is.
  if (own_model && options_.shadow.enabled) {
    // Cast shadow: darker by a bounded ratio, same chromaticity.
    const ShadowOptions& so = options_.shadow;
    const float lo = static_cast<float>(so.min_ratio), hi = static_cast<float>(so.max_ratio);
    const float chroma = static_cast<float>(so.max_chroma_change), gf = static_cast<float>(gain);
    long shadows = 0;
    for (int y = 0; y < h; ++y) {
      const uint8_t* f = bgr.ptr<uint8_t>(y);
      const float* g = s.background.ptr<float>(y);
      uint8_t* m = raw.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        if (!m[x]) continue;
        if (options_.method == Method::kWht && !NearShadowBlock(s, x / kBlock, y / kBlock)) continue;
        const float fb = f[x * 3], fg = f[x * 3 + 1], fr = f[x * 3 + 2];
        const float bb = gf * g[x * 3], bg = gf * g[x * 3 + 1], br = gf * g[x * 3 + 2];
        const float sf = fb + fg + fr, sb = bb + bg + br;
        if (sb < 30.f || sf < 3.f) continue;
        const float ratio = sf / sb;
        if (ratio < lo || ratio > hi) continue;
        const float d = std::max({std::abs(fb / sf - bb / sb), std::abs(fg / sf - bg / sb), std::abs(fr / sf - br / sb)});
        if (d <= chroma) {
          m[x] = 0;
          ++shadows;
        }
      }
    }
    report->shadow_pixels += shadows;
  }

  // Clean-up, within the bounding box of what was found (grown by the morphology's reach):
  // outside it everything is background, and a person fills a fraction of the frame.
  const CleanupOptions& co = options_.cleanup;
  mask->create(s.size, CV_8UC1);
  mask->setTo(0);
  const int reach = co.open_radius_px + co.close_radius_px + 1;
  const cv::Rect found = cv::boundingRect(raw);
  const cv::Rect work = cv::Rect(found.x - reach, found.y - reach, found.width + 2 * reach, found.height + 2 * reach) &
                        cv::Rect(0, 0, w, h);
  int best = 0;
  cv::Rect box;
  if (!found.empty()) {
    cv::Mat r = raw(work);
    if (!s.open_kernel.empty()) cv::morphologyEx(r, r, cv::MORPH_OPEN, s.open_kernel);
    if (!s.close_kernel.empty()) cv::morphologyEx(r, r, cv::MORPH_CLOSE, s.close_kernel);
    const int n = cv::connectedComponentsWithStats(r, s.labels, s.stats, s.centroids, 8, CV_32S);
    long best_area = 0;
    for (int l = 1; l < n; ++l) {
      const long a = s.stats.at<int>(l, cv::CC_STAT_AREA);
      if (a > best_area) best_area = a, best = l;
    }
    if (best > 0) {
      report->dropped_blobs = n - 2;
      const int bx0 = s.stats.at<int>(best, cv::CC_STAT_LEFT), by0 = s.stats.at<int>(best, cv::CC_STAT_TOP);
      const int bw = s.stats.at<int>(best, cv::CC_STAT_WIDTH), bh = s.stats.at<int>(best, cv::CC_STAT_HEIGHT);
      if (co.keep_largest) {
        for (int y = by0; y < by0 + bh; ++y) {
          const int* lab = s.labels.ptr<int>(y);
          uint8_t* m = mask->ptr<uint8_t>(work.y + y) + work.x;
          for (int x = bx0; x < bx0 + bw; ++x) m[x] = lab[x] == best ? 255 : 0;
        }
      } else {
        report->dropped_blobs = 0;
        r.copyTo((*mask)(work));
      }
      box = cv::Rect(work.x + bx0, work.y + by0, bw, bh);
    }
  }
  if (best > 0) {
    // Holes: background components inside the box (grown by one) that do not reach its frame.
    const cv::Rect grown = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & cv::Rect(0, 0, w, h);
    cv::bitwise_not((*mask)(grown), s.holes);
    const int nh = cv::connectedComponentsWithStats(s.holes, s.hole_labels, s.hole_stats, s.hole_centroids, 4, CV_32S);
    const double max_hole = co.max_hole_fraction * static_cast<double>(box.area());
    for (int l = 1; l < nh; ++l) {
      const int lx = s.hole_stats.at<int>(l, cv::CC_STAT_LEFT), ly = s.hole_stats.at<int>(l, cv::CC_STAT_TOP);
      const int lw = s.hole_stats.at<int>(l, cv::CC_STAT_WIDTH), lh = s.hole_stats.at<int>(l, cv::CC_STAT_HEIGHT);
      const bool touches = lx == 0 || ly == 0 || lx + lw == grown.width || ly + lh == grown.height;
      if (touches || s.hole_stats.at<int>(l, cv::CC_STAT_AREA) > max_hole) continue;
      for (int y = ly; y < ly + lh; ++y) {
        const int* lab = s.hole_labels.ptr<int>(y);
        uint8_t* m = mask->ptr<uint8_t>(grown.y + y) + grown.x;
        for (int x = lx; x < lx + lw; ++x) {
          if (lab[x] == l) m[x] = 255;
        }
      }
    }
    report->area = cv::countNonZero((*mask)(work));
    report->box = box;
    report->cut_by_border = box.x == 0 || box.y == 0 || box.x + box.width == w || box.y + box.height == h;
  }
  report->missing = report->area < static_cast<long>(co.min_area_fraction * static_cast<double>(w) * static_cast<double>(h)) ||
                    best == 0;
  if (!report->missing) {
    if (s.areas.size() >= 5) {
      s.recent.assign(s.areas.begin(), s.areas.end());  // reused: no allocation per frame
      std::nth_element(s.recent.begin(), s.recent.begin() + static_cast<long>(s.recent.size() / 2), s.recent.end());
      const long median = s.recent[s.recent.size() / 2];
      report->merged = static_cast<double>(report->area) > co.merge_factor * static_cast<double>(median);
    }
    // Every area joins the ring, merged or not: a lasting change (the person came closer)
    // becomes the new normal within a few frames instead of "merged" for ever.
    if (s.areas.size() < 15) {
      s.areas.push_back(report->area);
    } else {
      s.areas[s.area_next] = report->area;
      s.area_next = (s.area_next + 1) % s.areas.size();
    }
  }

  // Slow adaptation where there is no person: background blocks away from the silhouette (the
  // mask dilated by one block) follow the frame.
  // Every kAdaptEvery-th frame at kAdaptEvery times the rate: the same time constant for a
  // quarter of the work.
  if (own_model && options_.adapt_rate > 0 && ++s.adapt_countdown >= kAdaptEvery) {
    s.adapt_countdown = 0;
    const float a = static_cast<float>(std::min(1.0, options_.adapt_rate * kAdaptEvery));
    cv::dilate(*mask, s.tmp, cv::Mat(), cv::Point(-1, -1), kBlock);
    for (int y = 0; y < h; ++y) {
      const uint8_t* f = bgr.ptr<uint8_t>(y);
      const uint8_t* m = s.tmp.ptr<uint8_t>(y);
      float* g = s.background.ptr<float>(y);
      uint8_t* g8 = s.background8.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        if (m[x]) continue;
        for (int ch = 0; ch < 3; ++ch) {
          float& v = g[x * 3 + ch];
          v += a * (static_cast<float>(f[x * 3 + ch]) - v);
          g8[x * 3 + ch] = cv::saturate_cast<uint8_t>(v);
        }
      }
    }
    if (options_.method == Method::kWht) {
      for (int by = 0; by < s.blocks_y; ++by) {
        for (int bx = 0; bx < s.blocks_x; ++bx) {
          // Untouched when any pixel of the block is near the person.
          bool near = false;
          for (int y = by * kBlock; y < by * kBlock + kBlock && !near; ++y) {
            const uint8_t* m = s.tmp.ptr<uint8_t>(y) + bx * kBlock;
            near = m[0] || m[1] || m[2] || m[3];
          }
          if (near) continue;
          const size_t b = static_cast<size_t>(by) * static_cast<size_t>(s.blocks_x) + static_cast<size_t>(bx);
          float* g = s.bg_coeff.data() + b * 48;
          const float* c = s.frame_coeff.data() + b * 48;
          for (int k = 0; k < 48; ++k) g[k] += a * (c[k] - g[k]);
        }
      }
    }
  }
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

double MaskIoU(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size() && a.type() == CV_8UC1 && b.type() == CV_8UC1);
  long inter = 0, uni = 0;
  for (int y = 0; y < a.rows; ++y) {
    const uint8_t* p = a.ptr<uint8_t>(y);
    const uint8_t* q = b.ptr<uint8_t>(y);
    for (int x = 0; x < a.cols; ++x) {
      const bool u = p[x] != 0, v = q[x] != 0;
      inter += u && v ? 1 : 0;
      uni += u || v ? 1 : 0;
    }
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

double BoundaryFScore(const cv::Mat& a, const cv::Mat& truth, double tolerance_px) {
  CV_Assert(a.size() == truth.size() && a.type() == CV_8UC1 && truth.type() == CV_8UC1);
  auto outline = [](const cv::Mat& m) {
    cv::Mat bin = m != 0, eroded;
    cv::erode(bin, eroded, cv::Mat());
    return bin & ~eroded;
  };
  const cv::Mat pa = outline(a), pt = outline(truth);
  const int na = cv::countNonZero(pa), nt = cv::countNonZero(pt);
  if (na == 0 && nt == 0) return 1.0;
  if (na == 0 || nt == 0) return 0.0;
  // Distance from every pixel to the nearest outline pixel of the other mask.
  cv::Mat da, dt;
  cv::distanceTransform(~pt, dt, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::distanceTransform(~pa, da, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  long hit_a = 0, hit_t = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      if (pa.at<uint8_t>(y, x) && static_cast<double>(dt.at<float>(y, x)) <= tolerance_px) ++hit_a;
      if (pt.at<uint8_t>(y, x) && static_cast<double>(da.at<float>(y, x)) <= tolerance_px) ++hit_t;
    }
  }
  const double precision = static_cast<double>(hit_a) / na, recall = static_cast<double>(hit_t) / nt;
  return precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
}

}  // namespace geomocap::segment
