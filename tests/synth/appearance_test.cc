#include "geomocap/synth/appearance.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomocap/synth/contact_sheet.h"
#include "geomocap/synth/stick_figure.h"

namespace geomocap::synth {
namespace {

cv::Mat FigureMask() {
  cv::Mat mask = cv::Mat::zeros(240, 320, CV_8UC1);
  StickFigurePose pose;
  EXPECT_TRUE(NamedStickFigurePose("star", &pose));
  DrawStickFigure(pose, StickFigureGeometry{}, &mask);
  return mask;
}

AppearanceRenderer MakeRenderer(const AppearanceOptions& options, uint64_t seed) {
  auto r = AppearanceRenderer::Create({320, 240}, options, seed);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return std::move(r).value();
}

// Mean absolute difference per channel over the pixels where `where` is non-zero.
double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b, const cv::Mat& where) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d, where);
  return (m[0] + m[1] + m[2]) / 3;
}

double MeanBrightness(const cv::Mat& bgr) {
  const cv::Scalar m = cv::mean(bgr);
  return (m[0] + m[1] + m[2]) / 3;
}

TEST(Appearance, DeterministicPerSeedAndFrame) {
  const cv::Mat mask = FigureMask();
  const AppearanceRenderer a = MakeRenderer({}, 5), b = MakeRenderer({}, 5), c = MakeRenderer({}, 6);
  cv::Mat fa, fb, fc, fa_next;
  ASSERT_TRUE(a.Render(mask, nullptr, 3, &fa).ok());
  ASSERT_TRUE(b.Render(mask, nullptr, 3, &fb).ok());
  ASSERT_TRUE(c.Render(mask, nullptr, 3, &fc).ok());
  ASSERT_TRUE(a.Render(mask, nullptr, 4, &fa_next).ok());
  ASSERT_EQ(fa.type(), CV_8UC3);
  ASSERT_EQ(fa.size(), mask.size());
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(fa, fc, cv::NORM_L1), 0);
  EXPECT_GT(cv::norm(fa, fa_next, cv::NORM_L1), 0) << "sensor noise differs between frames";
}

TEST(Appearance, BackgroundOutsideTheMaskAndPersonStandsOut) {
  const cv::Mat mask = FigureMask();
  cv::Mat outside;
  cv::bitwise_not(mask, outside);
  AppearanceOptions clean;
  clean.noise_sigma = 0;
  clean.drift_amplitude = 0;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const AppearanceRenderer r = MakeRenderer(clean, seed);
    cv::Mat frame;
    ASSERT_TRUE(r.Render(mask, nullptr, 10, &frame).ok());
    EXPECT_EQ(MeanAbsDiff(frame, r.background(), outside), 0) << "seed " << seed;
    EXPECT_GT(MeanAbsDiff(frame, r.background(), mask), 30) << "seed " << seed;
    // The room is textured, not flat.
    cv::Mat grey, mean, stddev;
    cv::cvtColor(r.background(), grey, cv::COLOR_BGR2GRAY);
    cv::meanStdDev(grey, mean, stddev);
    EXPECT_GT(stddev.at<double>(0), 5) << "seed " << seed;
  }
  // With sensor noise the background is the room plus noise of about the given sigma
  // (mean |N(0, s)| = 0.8 s).
  AppearanceOptions noisy = clean;
  noisy.noise_sigma = 4;
  const AppearanceRenderer r = MakeRenderer(noisy, 1);
  cv::Mat frame;
  ASSERT_TRUE(r.Render(mask, nullptr, 10, &frame).ok());
  EXPECT_NEAR(MeanAbsDiff(frame, r.background(), outside), 0.8 * 4, 0.5);
}

TEST(Appearance, LightingDriftChangesMeanBrightness) {
  const cv::Mat mask = FigureMask();
  AppearanceOptions o;
  o.noise_sigma = 0;
  o.drift_amplitude = 0.1;
  o.drift_period_frames = 100;
  const AppearanceRenderer r = MakeRenderer(o, 3);
  AppearanceOptions steady = o;
  steady.drift_amplitude = 0;
  cv::Mat reference;
  ASSERT_TRUE(MakeRenderer(steady, 3).Render(mask, nullptr, 0, &reference).ok());
  double lo = 1e9, hi = -1e9;
  cv::Mat frame;
  for (int f = 0; f < 100; f += 10) {
    ASSERT_TRUE(r.Render(mask, nullptr, f, &frame).ok());
    const double b = MeanBrightness(frame);
    lo = std::min(lo, b);
    hi = std::max(hi, b);
    EXPECT_NEAR(b, r.Gain(f) * MeanBrightness(reference), 1.0) << "frame " << f;
  }
  EXPECT_GT(hi - lo, 15) << "a 10% gain drift moves the mean by well over 15 grey levels";
}

TEST(Appearance, PartImageSelectsPatternsPerRegion) {
  const cv::Mat mask = FigureMask();
  AppearanceOptions o;
  o.noise_sigma = 0;
  o.drift_amplitude = 0;
  const AppearanceRenderer r = MakeRenderer(o, 2);
  cv::Mat parts(mask.size(), CV_8UC1, cv::Scalar(3));
  parts.rowRange(0, 120).setTo(4);
  cv::Mat by_split, by_parts, by_parts_again;
  ASSERT_TRUE(r.Render(mask, nullptr, 0, &by_split).ok());
  ASSERT_TRUE(r.Render(mask, &parts, 0, &by_parts).ok());
  EXPECT_GT(MeanAbsDiff(by_split, by_parts, mask), 1);
  // Labels 1 (above the split) and 2 (below) wear the same clothes whichever way they come.
  AppearanceOptions split = o;
  split.upper_lower_split_y = 120;
  const AppearanceRenderer rs = MakeRenderer(split, 2);
  parts.rowRange(0, 120).setTo(1);
  parts.rowRange(120, 240).setTo(2);
  ASSERT_TRUE(rs.Render(mask, nullptr, 0, &by_split).ok());
  ASSERT_TRUE(rs.Render(mask, &parts, 0, &by_parts_again).ok());
  EXPECT_EQ(cv::norm(by_split, by_parts_again, cv::NORM_INF), 0);
  // Shirt and trousers differ.
  cv::Mat upper = cv::Mat::zeros(mask.size(), CV_8UC1), lower = upper.clone();
  mask.rowRange(0, 120).copyTo(upper.rowRange(0, 120));
  mask.rowRange(120, 240).copyTo(lower.rowRange(120, 240));
  const cv::Scalar a = cv::mean(by_split, upper), b = cv::mean(by_split, lower);
  EXPECT_GT(std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]), 30);
}

TEST(Appearance, RejectsBadInputs) {
  EXPECT_FALSE(AppearanceRenderer::Create({0, 10}, {}, 1).ok());
  AppearanceOptions o;
  o.drift_period_frames = 0;
  const auto bad = AppearanceRenderer::Create({32, 24}, o, 1);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("drift_period_frames"), std::string::npos);
  const AppearanceRenderer r = MakeRenderer({}, 1);
  cv::Mat frame;
  EXPECT_EQ(r.Render(cv::Mat::zeros(10, 10, CV_8UC1), nullptr, 0, &frame).code(), StatusCode::kInvalidArgument);
  const cv::Mat mask = FigureMask();
  const cv::Mat small = cv::Mat::zeros(10, 10, CV_8UC1);
  EXPECT_EQ(r.Render(mask, &small, 0, &frame).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.Render(mask, nullptr, 0, nullptr).code(), StatusCode::kInvalidArgument);
}

TEST(ContactSheet, GridSizeAndThumbnailPlacement) {
  std::vector<ContactSheetFrame> frames;
  for (int i = 0; i < 7; ++i) {
    ContactSheetFrame f;
    f.image = cv::Mat::zeros(240, 320, CV_8UC1);
    if (i == 5) f.image.setTo(255);
    f.frame = i * 10;
    if (i == 2) f.marks.push_back({{160, 120}, LabelColour(1)});
    frames.push_back(f);
  }
  ContactSheetOptions o;
  o.columns = 3;
  o.thumb_width = 80;
  o.margin_px = 4;
  o.caption_px = 14;
  const auto sheet = MakeContactSheet(frames, o);
  ASSERT_TRUE(sheet.ok()) << sheet.status().message();
  const int th = 60, rows = 3, cols = 3;
  EXPECT_EQ(sheet->type(), CV_8UC3);
  EXPECT_EQ(sheet->cols, cols * 80 + (cols + 1) * 4);
  EXPECT_EQ(sheet->rows, rows * (th + 14) + (rows + 1) * 4);
  auto cell = [&](int i) {
    return (*sheet)(cv::Rect(4 + (i % cols) * (80 + 4), 4 + (i / cols) * (th + 14 + 4), 80, th));
  };
  // Frame 5 is all person: its thumbnail is white; frame 4 is black.
  double lo = 0, hi = 0;
  cv::minMaxLoc(cell(5).reshape(1), &lo, &hi);
  EXPECT_EQ(lo, 255);
  cv::minMaxLoc(cell(4).reshape(1), &lo, &hi);
  EXPECT_EQ(hi, 0);
  // The mark of frame 2 is at the scaled position, in the label's colour (red).
  const cv::Vec3b mark = cell(2).at<cv::Vec3b>(30, 40);
  EXPECT_EQ(mark, cv::Vec3b(0, 0, 255));
  // Fewer frames than columns: one row of that many.
  const auto two = MakeContactSheet(std::span(frames).first(2), o);
  ASSERT_TRUE(two.ok());
  EXPECT_EQ(two->cols, 2 * 80 + 3 * 4);
  EXPECT_EQ(two->rows, th + 14 + 2 * 4);
}

TEST(ContactSheet, RejectsEmptyAndMixedSizes) {
  EXPECT_FALSE(MakeContactSheet({}, {}).ok());
  std::vector<ContactSheetFrame> frames(2);
  frames[0].image = cv::Mat::zeros(24, 32, CV_8UC1);
  frames[1].image = cv::Mat::zeros(20, 32, CV_8UC3);
  frames[1].frame = 9;
  const auto sheet = MakeContactSheet(frames, {});
  ASSERT_FALSE(sheet.ok());
  EXPECT_NE(sheet.status().message().find("frame 9"), std::string::npos);
}

TEST(ContactSheet, KeyFramesSpreadEvenly) {
  EXPECT_EQ(KeyFrames(100, 5), (std::vector<int>{0, 25, 50, 74, 99}));
  EXPECT_EQ(KeyFrames(3, 5), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(KeyFrames(10, 1), (std::vector<int>{0}));
  EXPECT_TRUE(KeyFrames(0, 4).empty());
}

}  // namespace
}  // namespace geomocap::synth
