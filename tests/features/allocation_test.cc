// Per-frame work reuses buffers: once warm, Extractor::Run and SkeletonAnalyzer::Run allocate
// nothing.
#include <gtest/gtest.h>

#include "geomocap/features/extractor.h"
#include "geomocap/features/skeleton.h"
#include "geomocap/synth/stick_figure.h"
#include "support/counting_allocator.h"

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
  test::StartCountingAllocations();
  for (int pass = 0; pass < 2; ++pass) {
    for (const cv::Mat& m : frames) {
      const Status s = extractor.Run(m, &c);
      if (!s.ok()) break;
    }
  }
  EXPECT_EQ(test::StopCountingAllocations(), 0);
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
  test::StartCountingAllocations();
  long points = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < frames.size(); ++i) {
      analyzer.Run(candidates[i], static_cast<int>(i), &result, &features);
      points += features.size();
    }
  }
  EXPECT_EQ(test::StopCountingAllocations(), 0);
  EXPECT_GT(points, 4L * static_cast<long>(frames.size()));  // the analysis really ran
}

}  // namespace
}  // namespace geomocap::features
