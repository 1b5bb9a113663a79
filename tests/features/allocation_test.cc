// Per-frame work reuses buffers: once warm, Extractor::Run and SkeletonAnalyzer::Run allocate
// nothing.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "geomocap/features/extractor.h"
#include "geomocap/features/skeleton.h"
#include "geomocap/synth/stick_figure.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

// Counting replacements of the global allocation functions for this test binary.
void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace geomocap::features {
namespace {

std::vector<cv::Mat> Sequence() {
  std::vector<cv::Mat> frames;
  const char* poses[] = {"stand", "star", "wave", "jump", "kick", "crouch"};
  for (const char* name : poses) {
    synth::StickFigurePose pose;
    synth::NamedStickFigurePose(name, &pose);
    synth::StickFigureGeometry g;
    g.height_px = 200;
    g.pelvis = {160, 120};
    cv::Mat m = cv::Mat::zeros(240, 320, CV_8UC1);
    synth::DrawStickFigure(pose, g, &m);
    frames.push_back(m);
  }
  return frames;
}

void ExpectNoAllocationOnceWarm(ExtractionOptions options) {
  const std::vector<cv::Mat> frames = Sequence();
  Extractor extractor(options);
  Candidates c;
  for (const cv::Mat& m : frames) ASSERT_TRUE(extractor.Run(m, &c).ok());  // warm-up
  g_allocations = 0;
  g_counting = true;
  for (int pass = 0; pass < 2; ++pass) {
    for (const cv::Mat& m : frames) {
      const Status s = extractor.Run(m, &c);
      if (!s.ok()) break;
    }
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(ExtractorAllocations, SlicesPathAllocatesNothingOnceWarm) { ExpectNoAllocationOnceWarm({}); }

TEST(ExtractorAllocations, ExactPathAllocatesNothingOnceWarm) {
  ExtractionOptions o;
  o.geodesic.method = GeodesicMethod::kExact;
  o.geodesic.metric = GridMetric::kChamfer34;
  ExpectNoAllocationOnceWarm(o);
}

TEST(ExtractorAllocations, IntraModeWithDebugMapAllocatesNothingOnceWarm) {
  ExtractionOptions o;
  o.mode = ExtractionMode::kIntra;
  o.keep_distance_map = true;
  ExpectNoAllocationOnceWarm(o);
}

// Thinning, links, pruning, the skeleton maps and the torso axis reuse the analyzer's buffers.
TEST(SkeletonAllocations, AnalyzerAllocatesNothingOnceWarm) {
  const std::vector<cv::Mat> frames = Sequence();
  ExtractionOptions o;
  o.mode = ExtractionMode::kIntra;
  Extractor extractor(o);
  std::vector<Candidates> candidates(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) ASSERT_TRUE(extractor.Run(frames[i], &candidates[i]).ok());
  SkeletonAnalyzer analyzer(SkeletonOptions{});
  SkeletonResult result;
  IntraFeatures features;
  for (size_t i = 0; i < frames.size(); ++i) analyzer.Run(candidates[i], static_cast<int>(i), &result, &features);
  g_allocations = 0;
  g_counting = true;
  long points = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < frames.size(); ++i) {
      analyzer.Run(candidates[i], static_cast<int>(i), &result, &features);
      points += features.size();
    }
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(points, 4L * static_cast<long>(frames.size()));  // the analysis really ran
}

}  // namespace
}  // namespace geomocap::features
