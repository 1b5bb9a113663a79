#include "geomocap/segment/segmenter.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "segmenter_impl.h"

namespace geomocap::segment {

using detail::kAdaptEvery;
using detail::kBlock;
using detail::ClearMat;
using detail::MedianGain;
using detail::PixelTest;
using detail::ShadowPixels;

std::string_view MethodName(Method m) {
  switch (m) {
    case Method::kGauss: return "gauss";
    case Method::kWht: return "wht";
    case Method::kNaive: return "naive";
    case Method::kMog2: return "mog2";
    case Method::kKnn: return "knn";
  }
  return "?";
}

bool ParseMethod(std::string_view name, Method* out) {
  for (Method m : {Method::kGauss, Method::kWht, Method::kNaive, Method::kMog2, Method::kKnn}) {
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
  if (!(plate_noise_sigma >= 0 && plate_noise_sigma <= 50)) return fail("plate_noise_sigma must be in [0, 50]");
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
  if (!(cleanup.join_gap >= 0 && cleanup.join_gap <= 0.5)) return fail("cleanup.join_gap must be in [0, 0.5] (of the silhouette height)");
  if (!(cleanup.join_min_area >= 0 && cleanup.join_min_area <= 1)) return fail("cleanup.join_min_area must be in [0, 1]");
  std::string why;
  if (!gauss.IsValid(&why)) {
    if (error) *error = "gauss." + why;
    return false;
  }
  return true;
}

bool GaussOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(grow_sigmas > 0 && grow_sigmas <= seed_sigmas && seed_sigmas < 1000)) {
    return fail("thresholds must satisfy 0 < grow_sigmas <= seed_sigmas < 1000");
  }
  if (!(prior_sigmas > 0 && prior_sigmas <= seed_sigmas)) return fail("prior_sigmas must be in (0, seed_sigmas]");
  if (prior_radius_px < 0 || prior_radius_px > 50) return fail("prior_radius_px must be in [0, 50]");
  if (!(texture_weight >= 0 && texture_weight <= 10)) return fail("texture_weight must be in [0, 10]");
  if (!(min_noise > 0 && min_noise < 100)) return fail("min_noise must be in (0, 100) grey levels");
  if (!(edge_spread >= 0 && edge_spread <= 10)) return fail("edge_spread must be in [0, 10]");
  if (!(hole_sigmas > 0 && std::isfinite(hole_sigmas))) return fail("hole_sigmas must be positive");
  if (!(shadow_texture_sigmas > 0 && shadow_texture_sigmas < 1000)) return fail("shadow_texture_sigmas must be in (0, 1000)");
  if (!(shadow_band >= 0 && shadow_band <= 1)) return fail("shadow_band must be in [0, 1]");
  if (!(shadow_plain_max_ratio > 0 && shadow_plain_max_ratio <= 1)) return fail("shadow_plain_max_ratio must be in (0, 1]");
  if (!(shake_tolerance >= 0 && shake_tolerance <= 1)) return fail("shake_tolerance must be in [0, 1]");
  return true;
}

namespace detail {

// The lighting gain, frame over `reference`, as the median ratio of sums over the first row of
// every other block of every fourth block row: the median of those 1 / 8 of the blocks is the
// same (the person covers well under half of them), and 1 / 16 of the rows is read from memory
// (the frame is not in the cache yet: reading, not adding, is what costs here).
double MedianGain(const cv::Mat& bgr, const cv::Mat& reference8, std::vector<float>* ratios) {
  ratios->clear();
  for (int y = 0; y + kBlock <= bgr.rows; y += 4 * kBlock) {
    const uint8_t* f = bgr.ptr<uint8_t>(y);
    const uint8_t* b = reference8.ptr<uint8_t>(y);
    for (int x = 0; x + kBlock <= bgr.cols; x += 2 * kBlock) {
      int sf = 0, sb = 0;  // integer sums: exact, no float dependency chain
      for (int i = x * 3; i < (x + kBlock) * 3; ++i) sf += f[i], sb += b[i];
      if (sb > 8) ratios->push_back(static_cast<float>(sf) / static_cast<float>(sb));
    }
  }
  if (ratios->empty()) return 1;
  const auto mid = ratios->begin() + static_cast<long>(ratios->size() / 2);
  std::nth_element(ratios->begin(), mid, ratios->end());
  return std::clamp(static_cast<double>(*mid), 0.5, 2.0);
}

// Max over channels of |frame - gain x background| > t, for the pixels [x0, x1) of row y.
void PixelTest(const cv::Mat& bgr, const cv::Mat& background8, float gain, float t, int y, int x0, int x1, cv::Mat* raw) {
  const uint8_t* f = bgr.ptr<uint8_t>(y);
  const uint8_t* g = background8.ptr<uint8_t>(y);
  uint8_t* out = raw->ptr<uint8_t>(y);
  for (int x = x0; x < x1; ++x) {
    float d = 0;
    for (int ch = 0; ch < 3; ++ch) {
      d = std::max(d, std::abs(static_cast<float>(f[x * 3 + ch]) - gain * static_cast<float>(g[x * 3 + ch])));
    }
    out[x] = d > t ? 255 : 0;
  }
}


// Cast shadow at pixel level: darker than the background by a bounded ratio, same chromaticity.
// Clears the shadow pixels of row y in [x0, x1) and returns how many.
long ShadowPixels(const cv::Mat& bgr, const cv::Mat& background8, float gain, const ShadowOptions& so, int y, int x0, int x1,
                  cv::Mat* raw, cv::Mat* shadowed) {
  const float lo = static_cast<float>(so.min_ratio), hi = static_cast<float>(so.max_ratio);
  const float chroma = static_cast<float>(so.max_chroma_change);
  const uint8_t* f = bgr.ptr<uint8_t>(y);
  const uint8_t* g = background8.ptr<uint8_t>(y);
  uint8_t* m = raw->ptr<uint8_t>(y);
  long shadows = 0;
  for (int x = x0; x < x1; ++x) {
    if (!m[x]) continue;
    const float fb = f[x * 3], fg = f[x * 3 + 1], fr = f[x * 3 + 2];
    const float bb = gain * static_cast<float>(g[x * 3]), bg = gain * static_cast<float>(g[x * 3 + 1]);
    const float br = gain * static_cast<float>(g[x * 3 + 2]);
    const float sf = fb + fg + fr, sb = bb + bg + br;
    if (sb < 30.f || sf < 3.f) continue;
    const float ratio = sf / sb;
    if (ratio < lo || ratio > hi) continue;
    const float d = std::max({std::abs(fb / sf - bb / sb), std::abs(fg / sf - bg / sb), std::abs(fr / sf - br / sb)});
    if (d <= chroma) {
      m[x] = 0;
      if (shadowed) shadowed->ptr<uint8_t>(y)[x] = 255;
      ++shadows;
    }
  }
  return shadows;
}

void ClearMat(cv::Mat* m) {
  // Mat::setTo allocates on every call; rows of a Mat are contiguous.
  for (int y = 0; y < m->rows; ++y) std::memset(m->ptr<uint8_t>(y), 0, static_cast<size_t>(m->cols) * m->elemSize());
}


}  // namespace detail

namespace {

// One row of the background following the frame divided by the lighting gain at `rate`, except
// where `near` is set. The model keeps the brightness it started with and the gain carries the
// global drift: a model adapted to the drift everywhere except where the person stood would
// disagree with the gain there (stale pixels flagged as person). Values are clamped to
// [0, 255], so + 0.5 and a truncation round them.
GEOMOCAP_VECTOR_CLONES void AdaptRow(const uint8_t* __restrict f, const uint8_t* __restrict near, float rate, float inv_gain,
                                     int w, float* __restrict g, uint8_t* __restrict g8) {
  for (int x = 0; x < w; ++x) {
    const float r = near[x] ? 0.f : rate;  // branch-free, so that it vectorises
    for (int ch = 0; ch < 3; ++ch) {
      float& v = g[x * 3 + ch];
      v += r * (std::min(255.f, static_cast<float>(f[x * 3 + ch]) * inv_gain) - v);
      g8[x * 3 + ch] = static_cast<uint8_t>(v + 0.5f);
    }
  }
}
}  // namespace

Segmenter::Segmenter(const SegmentOptions& options) : options_(options), state_(std::make_unique<State>()) {}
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

namespace {
cv::Ptr<cv::BackgroundSubtractor> MakeModel(Method m) {
  if (m == Method::kMog2) return cv::createBackgroundSubtractorMOG2(500, 16, true);
  if (m == Method::kKnn) return cv::createBackgroundSubtractorKNN(500, 400, true);
  return {};
}
}  // namespace

namespace {
void ResetState(const cv::Mat& plate, const SegmentOptions& options, Segmenter::State* state) {
  const Method method = options.method;
  Segmenter::State& s = *state;
  s.size = plate.size();
  plate.copyTo(s.background8);
  plate.convertTo(s.background, CV_32FC3);
  plate.copyTo(s.plate);
  s.blocks_x = s.size.width / kBlock;
  s.blocks_y = s.size.height / kBlock;
  const size_t blocks = static_cast<size_t>(s.blocks_x) * static_cast<size_t>(s.blocks_y);
  s.block_fg.assign(blocks, 0);
  s.block_shadow.assign(blocks, 0);
  s.near_shadow.assign(blocks, 0);
  s.vert.assign(static_cast<size_t>(s.blocks_x) * kBlock * 3 * 4, 0.f);
  s.areas.clear();
  s.area_next = 0;
  s.adapt_countdown = 0;
  s.model = MakeModel(method);
  if (method == Method::kGauss) detail::GaussReset(options.gauss, &s);
  s.ready = true;
}
}  // namespace

Status Segmenter::SetBackground(const cv::Mat& plate) {
  if (plate.empty() || plate.type() != CV_8UC3) return InvalidArgumentError("background: expected a colour (8-bit, 3 channels) image");
  State& s = *state_;
  ResetState(plate, options_, &s);
  if (s.model) {
    // One image is a sample without spread: a mixture trained on it alone takes every flicker
    // of sensor noise for a person. Copies with the nominal sensor noise teach it the spread.
    cv::RNG rng(0x5e9);
    cv::Mat noise(plate.size(), CV_16SC3), noisy;
    cv::Mat ignored;
    for (int k = 0; k < 20; ++k) {
      rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(options_.plate_noise_sigma));
      cv::add(plate, noise, noisy, cv::noArray(), CV_8UC3);
      s.model->apply(k == 0 ? plate : noisy, ignored, k == 0 ? 1.0 : 0.1);
    }
  }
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
  ResetState(median, options_, state_.get());
  // The mixtures learn from the frames themselves, sensor noise and all.
  if (state_->model) {
    cv::Mat ignored;
    for (size_t i = 0; i < frames.size(); ++i) state_->model->apply(frames[i], ignored, i == 0 ? 1.0 : 1.0 / static_cast<double>(i + 1));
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
  const bool own_model = options_.method == Method::kGauss || options_.method == Method::kWht || options_.method == Method::kNaive;
  const ShadowOptions& so = options_.shadow;
  double gain = 1;
  // Slow adaptation runs every kAdaptEvery-th frame at kAdaptEvery times the rate: the same time
  // constant for a quarter of the work. Cast shadows are marked on those frames: they are not
  // the person, but a model that learnt the shadow would take the lit floor for a person later.
  const bool adapt_now = own_model && options_.adapt_rate > 0 && ++s.adapt_countdown >= kAdaptEvery;
  cv::Mat* shadowed = nullptr;
  if (adapt_now) {
    s.adapt_countdown = 0;
    s.near.create(s.size, CV_8UC1);
    ClearMat(&s.near);
    shadowed = &s.near;
  }

  if (options_.method == Method::kWht || options_.method == Method::kGauss) {
    if (options_.compensate_gain) gain = detail::MedianGain(bgr, s.background8, &s.ratios);
    if (options_.method == Method::kWht) {
      detail::WhtDecide(bgr, options_, static_cast<float>(gain), shadowed, &s, &raw, report);
    } else {
      detail::GaussDecide(bgr, options_, static_cast<float>(gain), shadowed, &s, &raw, report);
    }
  } else if (options_.method == Method::kNaive) {
    // Gain from the mean brightness ratio of the whole frame (the naive method's only help).
    if (options_.compensate_gain) {
      const cv::Scalar mf = cv::mean(bgr), mb = cv::mean(s.background8);
      const double sf = mf[0] + mf[1] + mf[2], sb = mb[0] + mb[1] + mb[2];
      if (sb > 1) gain = std::clamp(sf / sb, 0.5, 2.0);
    }
    const float gf = static_cast<float>(gain);
    for (int y = 0; y < h; ++y) {
      PixelTest(bgr, s.background8, gf, static_cast<float>(options_.naive_threshold), y, 0, w, &raw);
      if (so.enabled) report->shadow_pixels += ShadowPixels(bgr, s.background8, gf, so, y, 0, w, &raw, shadowed);
    }
  } else {
    // The mixtures adapt too slowly for a lighting drift (their rate must stay low, or they
    // absorb a person who stands still): they see the frame brought back to the plate's
    // brightness by the same median block gain as kWht.
    const cv::Mat* input = &bgr;
    if (options_.compensate_gain) {
      gain = MedianGain(bgr, s.plate, &s.ratios);
      bgr.convertTo(s.normalised, CV_8UC3, 1.0 / gain);
      input = &s.normalised;
    }
    // A fixed, slow rate: the automatic one (1 / frames seen) is fast right after training and
    // absorbs a person who moves slowly.
    s.model->apply(*input, raw, options_.model_learning_rate);
    // MOG2 and KNN mark shadows 127: background when suppressing, person otherwise.
    long shadows = 0;
    for (int y = 0; y < h; ++y) {
      uint8_t* m = raw.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        shadows += m[x] == 127 ? 1 : 0;
        m[x] = m[x] == 255 || (m[x] == 127 && !so.enabled) ? 255 : 0;
      }
    }
    if (so.enabled) report->shadow_pixels = shadows;
  }
  report->gain = gain;

  // Clean-up, within the bounding box of what was found (grown by the morphology's reach):
  // outside it everything is background, and a person fills a fraction of the frame.
  const CleanupOptions& co = options_.cleanup;
  mask->create(s.size, CV_8UC1);
  ClearMat(mask);
  const int reach = co.open_radius_px + co.close_radius_px + 1;
  const cv::Rect found = cv::boundingRect(raw);
  const cv::Rect work = cv::Rect(found.x - reach, found.y - reach, found.width + 2 * reach, found.height + 2 * reach) &
                        cv::Rect(0, 0, w, h);
  detail::BlobStats blob;
  if (!found.empty()) {
    cv::Mat r = raw(work);
    detail::ErodeRect(r, co.open_radius_px, &s.morph_scratch);  // open: specks go
    detail::DilateRect(r, co.open_radius_px, &s.morph_scratch);
    detail::DilateRect(r, co.close_radius_px, &s.morph_scratch);  // close: cracks shut
    detail::ErodeRect(r, co.close_radius_px, &s.morph_scratch);
    blob = s.labeller.LargestBlob(r, co.keep_largest, co.join_gap, co.join_min_area);
    r.copyTo((*mask)(work));
  }
  cv::Rect box;
  if (blob.area > 0) {
    box = blob.box + work.tl();
    report->dropped_blobs = co.keep_largest ? blob.components - 1 - blob.joined : 0;
    report->joined_blobs = blob.joined;
    // Holes: background regions inside the box (grown by one) that do not reach its frame.
    const cv::Rect grown = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & cv::Rect(0, 0, w, h);
    cv::Mat inside = (*mask)(grown);
    const long max_hole = static_cast<long>(co.max_hole_fraction * static_cast<double>(box.area()));
    long filled = 0;
    if (options_.method == Method::kGauss) {
      const State& cs = s;
      const cv::Rect& at = grown;
      const detail::RunScore evidence = [&cs, &at](int y, int x0, int x1) {
        return detail::GaussEvidenceSum(cs, y + at.y, x0 + at.x, x1 + at.x);
      };
      filled = s.labeller.FillHoles(inside, max_hole, evidence, options_.gauss.hole_sigmas);
    } else {
      filled = s.labeller.FillHoles(inside, max_hole);
    }
    report->area = co.keep_largest ? blob.area + filled : cv::countNonZero((*mask)(work));
    report->box = box;
    report->cut_by_border = box.x == 0 || box.y == 0 || box.x + box.width == w || box.y + box.height == h;
  }
  report->missing = blob.area == 0 ||
                    report->area < static_cast<long>(co.min_area_fraction * static_cast<double>(w) * static_cast<double>(h));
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

  // Slow adaptation where there is no person: pixels away from the silhouette and its cast
  // shadow (both dilated by one block) follow the frame.
  if (adapt_now) {
    const float a = static_cast<float>(std::min(1.0, options_.adapt_rate * kAdaptEvery));
    if (blob.area > 0) {
      for (int y = work.y; y < work.y + work.height; ++y) {
        const uint8_t* m = mask->ptr<uint8_t>(y);
        uint8_t* n = s.near.ptr<uint8_t>(y);
        for (int x = work.x; x < work.x + work.width; ++x) n[x] |= m[x];
      }
    }
    detail::DilateRect(s.near, kBlock, &s.morph_scratch);
    for (int y = 0; y < h; ++y) {
      AdaptRow(bgr.ptr<uint8_t>(y), s.near.ptr<uint8_t>(y), a, static_cast<float>(1.0 / gain), w, s.background.ptr<float>(y),
               s.background8.ptr<uint8_t>(y));
    }
    if (options_.method == Method::kGauss) detail::GaussAdapt(bgr, s.near, options_.gauss, static_cast<float>(gain), a, &s);
  }
  if (options_.method == Method::kGauss) detail::GaussRemember(*mask, options_.gauss, &s);
  return Status::Ok();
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
