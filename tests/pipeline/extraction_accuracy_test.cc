// Accuracy thresholds of the extraction stage on rendered sequences with exact ground truth
// (docs/ACCURACY.md has the full table; this keeps its clean-sequence figures from regressing).
#include <cstdio>

#include <gtest/gtest.h>

#include "geomocap/evaluation/extraction_eval.h"
#include "geomocap/synth/sequence.h"
#include "support/test_paths.h"

namespace geomocap::pipeline {
namespace {

TEST(ExtractionAccuracy, CleanFrontalSequencesReachEveryVisibleExtremity) {
  const auto dir = test::MakeTempDir("accuracy");
  for (const char* motion : {"wave", "wheelchair", "jumping_jacks"}) {
    synth::SequenceOptions o;
    o.motion = motion;
    o.camera.image_size = cv::Size(320, 240);
    o.max_frames = 90;
    ASSERT_TRUE(synth::RenderSequence(o, dir / motion).ok()) << motion;
    features::ExtractionOptions extraction;
    extraction.mode = features::ExtractionMode::kIntra;
    auto r = EvaluateExtraction(dir / motion / "front", extraction, eval::EvalOptions{});
    ASSERT_TRUE(r.ok()) << r.status().message();
    std::printf("%-14s visible reached %.1f %%, candidates outside regions %.1f %%\n", motion,
                r->report.detected_percent, r->report.outside_percent);
    EXPECT_GE(r->report.detected_percent, 95.0) << motion;
    EXPECT_LE(r->report.outside_percent, 5.0) << motion;
    EXPECT_EQ(r->candidates.size(), 90u);
  }
  std::filesystem::remove_all(dir);
}

TEST(ExtractionAccuracy, MissingViewIsANamedError) {
  auto r = EvaluateExtraction("/nonexistent/view", features::ExtractionOptions{}, eval::EvalOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("/nonexistent/view"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::pipeline
