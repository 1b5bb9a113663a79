// Per-frame work reuses buffers: once warm, Segmenter::Apply allocates nothing with the
// thesis's methods (kWht, kNaive), shadow suppression and clean-up included.
#include <gtest/gtest.h>

#include "geomocap/segment/segmenter.h"
#include "geomocap/synth/appearance.h"
#include "geomocap/synth/stick_figure.h"
#include "support/counting_allocator.h"

namespace geomocap::segment {
namespace {

struct Scene {
  cv::Mat background;
  std::vector<cv::Mat> frames;
};

Scene Render() {
  Scene scene;
  auto renderer = synth::AppearanceRenderer::Create({320, 240}, synth::AppearanceOptions{}, 3);
  EXPECT_TRUE(renderer.ok());
  if (!renderer.ok()) return scene;
  renderer->background().copyTo(scene.background);
  const char* poses[] = {"stand", "star", "wave", "jump", "kick", "crouch"};
  int k = 0;
  for (const char* name : poses) {
    synth::StickFigurePose pose;
    synth::NamedStickFigurePose(name, &pose);
    synth::StickFigureGeometry g;
    g.height_px = 180;
    g.pelvis = {150.0 + 4 * k, 130};
    cv::Mat mask = cv::Mat::zeros(240, 320, CV_8UC1), bgr;
    synth::DrawStickFigure(pose, g, &mask);
    EXPECT_TRUE(renderer->Render(mask, nullptr, k++, &bgr).ok());
    scene.frames.push_back(bgr);
  }
  return scene;
}

void ExpectNoAllocationOnceWarm(Method method) {
  const Scene scene = Render();
  ASSERT_FALSE(scene.frames.empty());
  SegmentOptions options;
  options.method = method;
  Segmenter segmenter(options);
  ASSERT_TRUE(segmenter.SetBackground(scene.background).ok());
  cv::Mat mask;
  FrameReport report;
  int frame = 0;
  // Warm-up: long enough for the area ring (15 frames) and an adaptation step to fill.
  for (int pass = 0; pass < 4; ++pass) {
    for (const cv::Mat& f : scene.frames) ASSERT_TRUE(segmenter.Apply(f, frame++, &mask, &report).ok());
  }
  test::StartCountingAllocations();
  long found = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (const cv::Mat& f : scene.frames) {
      if (!segmenter.Apply(f, frame++, &mask, &report).ok()) break;
      found += report.area;
    }
  }
  EXPECT_EQ(test::StopCountingAllocations(), 0) << MethodName(method);
  EXPECT_GT(found, 0);  // the frames held a person: the whole path ran
}

TEST(SegmenterAllocation, WhtAllocatesNothingOnceWarm) { ExpectNoAllocationOnceWarm(Method::kWht); }
TEST(SegmenterAllocation, NaiveAllocatesNothingOnceWarm) { ExpectNoAllocationOnceWarm(Method::kNaive); }
TEST(SegmenterAllocation, GaussAllocatesNothingOnceWarm) { ExpectNoAllocationOnceWarm(Method::kGauss); }

}  // namespace
}  // namespace geomocap::segment
