#include "geomocap/features/extractor.h"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomocap/synth/stick_figure.h"
#include "support/shapes.h"

namespace geomocap::features {
namespace {

struct Figure {
  cv::Mat mask;
  synth::StickFigureTips tips;
};

Figure DrawFigure(const std::string& pose_name, cv::Size size = {320, 240}, double height_fraction = 0.7) {
  synth::StickFigurePose pose;
  EXPECT_TRUE(synth::NamedStickFigurePose(pose_name, &pose)) << pose_name;
  synth::StickFigureGeometry g;
  g.height_px = height_fraction * size.height;
  // Low enough that raised hands stay inside the image.
  g.pelvis = cv::Point2d(size.width / 2.0, size.height * 0.56);
  Figure f;
  f.mask = cv::Mat::zeros(size, CV_8UC1);
  f.tips = synth::DrawStickFigure(pose, g, &f.mask);
  return f;
}

// How far from the exact tip a crucial point may lie: the middle of the flat zone of g sits a
// few pixels along the contour from the sharpest point, within the extremity's own width.
double TipRadius(cv::Size size, double height_fraction = 0.7) { return 0.06 * height_fraction * size.height; }

std::vector<cv::Point2d> Tips(const synth::StickFigureTips& t) {
  return {t.head, t.left_hand, t.right_hand, t.left_foot, t.right_foot};
}

Candidates Extract(const cv::Mat& mask, ExtractionOptions options = {}) {
  Extractor extractor(options);
  EXPECT_TRUE(extractor.Validate().ok());
  Candidates c;
  EXPECT_TRUE(extractor.Run(mask, &c).ok());
  return c;
}

// Each expected tip has its own maximum within `radius` pixels.
void ExpectOneMaximumPerTip(const Candidates& c, const std::vector<cv::Point2d>& tips, double radius,
                            const std::string& what) {
  std::vector<bool> used(c.maxima.size(), false);
  for (size_t t = 0; t < tips.size(); ++t) {
    int best = -1;
    double best_d = radius;
    for (size_t i = 0; i < c.maxima.size(); ++i) {
      const cv::Point p = c.contour[static_cast<size_t>(c.maxima[i].index)];
      const double d = std::hypot(p.x - tips[t].x, p.y - tips[t].y);
      if (!used[i] && d <= best_d) {
        best = static_cast<int>(i);
        best_d = d;
      }
    }
    double nearest = 1e9;
    for (const CircularMaximum& m : c.maxima) {
      const cv::Point p = c.contour[static_cast<size_t>(m.index)];
      nearest = std::min(nearest, std::hypot(p.x - tips[t].x, p.y - tips[t].y));
    }
    EXPECT_GE(best, 0) << what << ": no maximum within " << radius << " px of tip " << t << " ("
                       << tips[t].x << "," << tips[t].y << "), nearest at " << nearest << " px";
    if (best >= 0) used[static_cast<size_t>(best)] = true;
  }
}

TEST(Extractor, StarFigureGivesExactlyItsFiveExtremities) {
  const Figure f = DrawFigure("star");
  for (GeodesicMethod method : {GeodesicMethod::kSlices, GeodesicMethod::kExact, GeodesicMethod::kMorphological}) {
    ExtractionOptions o;
    o.geodesic.method = method;
    const Candidates c = Extract(f.mask, o);
    EXPECT_EQ(c.maxima.size(), 5u) << "method " << static_cast<int>(method);
    ExpectOneMaximumPerTip(c, Tips(f.tips), TipRadius(f.mask.size()), "star");
  }
}

TEST(Extractor, PosesWithClearExtremitiesGiveFive) {
  for (const char* pose : {"star", "t_pose", "arms_up", "jump", "wave", "kick"}) {
    const Figure f = DrawFigure(pose);
    ExtractionOptions o;
    o.h_fraction = 0.05f;
    const Candidates c = Extract(f.mask, o);
    EXPECT_EQ(c.maxima.size(), 5u) << pose;
    ExpectOneMaximumPerTip(c, Tips(f.tips), TipRadius(f.mask.size()), pose);
  }
}

TEST(Extractor, ScaleInvariantDefaults) {
  for (cv::Size size : {cv::Size(160, 120), cv::Size(640, 480), cv::Size(1280, 720)}) {
    const Figure f = DrawFigure("star", size);
    const Candidates c = Extract(f.mask);
    EXPECT_EQ(c.maxima.size(), 5u) << size;
    ExpectOneMaximumPerTip(c, Tips(f.tips), TipRadius(size), "star");
  }
}

// Thesis Table 2.1: low H keeps noise maxima, a moderate H keeps exactly the extremities.
TEST(Extractor, HTradeOffOnNoisyBorders) {
  Figure f = DrawFigure("star", {640, 480});
  // Block-quantise the border as 4x4 Walsh-Hadamard segmentation would, and add bumps.
  cv::Mat small;
  cv::resize(f.mask, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  cv::threshold(small, small, 100, 255, cv::THRESH_BINARY);
  cv::resize(small, f.mask, cv::Size(640, 480), 0, 0, cv::INTER_NEAREST);
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> ux(0, 639), uy(0, 479);
  for (int i = 0; i < 400; ++i) {
    const cv::Point p(ux(rng), uy(rng));
    cv::circle(f.mask, p, 3, 255, cv::FILLED);
  }
  std::printf("%8s %10s\n", "H (px)", "maxima");
  size_t previous = SIZE_MAX;
  size_t at_low = 0, at_moderate = 0;
  for (float h : {0.5f, 2.f, 4.f, 8.f, 16.f, 24.f}) {
    ExtractionOptions o;
    o.h_pixels = h;
    const Candidates c = Extract(f.mask, o);
    std::printf("%8.1f %10zu\n", static_cast<double>(h), c.maxima.size());
    EXPECT_LE(c.maxima.size(), previous) << "H " << h;
    previous = c.maxima.size();
    if (h == 0.5f) at_low = c.maxima.size();
    if (h == 16.f) {
      at_moderate = c.maxima.size();
      ExpectOneMaximumPerTip(c, Tips(f.tips), TipRadius(f.mask.size()) + 4, "noisy star at H 16");
    }
  }
  EXPECT_GT(at_low, 8u);
  EXPECT_EQ(at_moderate, 5u);
}

TEST(Extractor, IntraModeRaisesHUntilAtMostFive) {
  Figure f = DrawFigure("stand", {640, 480});
  ExtractionOptions o;
  o.h_pixels = 0.5f;
  const Candidates loose = Extract(f.mask, o);
  ASSERT_GT(loose.maxima.size(), 5u);
  o.mode = ExtractionMode::kIntra;
  const Candidates intra = Extract(f.mask, o);
  EXPECT_LE(intra.maxima.size(), 5u);
  EXPECT_GE(intra.maxima.size(), 2u);
  EXPECT_GT(intra.h_retries, 0);
  EXPECT_GT(intra.h_used, 0.5f);
}

// Thesis Fig. 2.27-2.28: a low H reaches finger-level extremities when resolution allows.
TEST(Extractor, LowHReachesFingers) {
  const test::HandInfo hand = test::Hand(400);
  ExtractionOptions o;
  o.h_pixels = 4;
  const Candidates c = Extract(hand.mask, o);
  std::vector<cv::Point2d> tips(hand.tips.begin(), hand.tips.end());
  ExpectOneMaximumPerTip(c, tips, 12.0, "fingers");
  EXPECT_GE(c.maxima.size(), 5u);
  o.h_pixels = 150;
  EXPECT_LT(Extract(hand.mask, o).maxima.size(), 5u);
}

TEST(Extractor, EmptyMaskIsDefinedAndEmpty) {
  const Candidates c = Extract(cv::Mat::zeros(48, 64, CV_8UC1));
  EXPECT_TRUE(c.empty());
  EXPECT_TRUE(c.contour.empty());
  EXPECT_TRUE(c.maxima.empty());
  EXPECT_TRUE(c.ToFrameCandidates(3).candidates.empty());
  EXPECT_EQ(c.ToFrameCandidates(3).frame, 3);
}

TEST(Extractor, AllForegroundGivesTheFourCorners) {
  const Candidates c = Extract(cv::Mat(60, 80, CV_8UC1, cv::Scalar(255)));
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c.centre.seed, cv::Point(40, 30));  // (79/2, 59/2) rounded half away from zero
  ASSERT_EQ(c.maxima.size(), 4u);
  for (const CircularMaximum& m : c.maxima) {
    const cv::Point p = c.contour[static_cast<size_t>(m.index)];
    EXPECT_TRUE((p.x == 0 || p.x == 79) && (p.y == 0 || p.y == 59)) << p;
  }
}

TEST(Extractor, OnePixelAndTinyBlobsHaveNoExtremity) {
  cv::Mat m = cv::Mat::zeros(10, 10, CV_8UC1);
  m.at<uint8_t>(9, 9) = 255;  // at the border
  const Candidates c = Extract(m);
  EXPECT_FALSE(c.empty());
  EXPECT_EQ(c.contour.size(), 1u);
  EXPECT_TRUE(c.maxima.empty());
}

TEST(Extractor, BlobTouchingTheBorderKeepsItsExtremities) {
  const Figure f = DrawFigure("star");
  cv::Mat shifted = cv::Mat::zeros(f.mask.size(), CV_8UC1);
  // Cut the figure at the image's bottom: feet leave the frame, the legs touch the border.
  f.mask(cv::Rect(0, 40, 320, 200)).copyTo(shifted(cv::Rect(0, 0, 320, 200)));
  const Candidates c = Extract(shifted);
  EXPECT_GE(c.maxima.size(), 3u);
  ExpectOneMaximumPerTip(c, {f.tips.head - cv::Point2d(0, 40), f.tips.left_hand - cv::Point2d(0, 40),
                             f.tips.right_hand - cv::Point2d(0, 40)},
                         TipRadius(f.mask.size()), "cut star");
}

TEST(Extractor, KeepsLargestBlobAndReportsDropped) {
  Figure f = DrawFigure("star");
  cv::circle(f.mask, cv::Point(20, 20), 5, 255, cv::FILLED);
  cv::circle(f.mask, cv::Point(300, 20), 4, 255, cv::FILLED);
  const Candidates c = Extract(f.mask);
  EXPECT_EQ(c.silhouette.dropped_components, 2);
  EXPECT_EQ(c.maxima.size(), 5u);
}

TEST(Extractor, RejectsWrongMaskTypesWithAMessage) {
  Extractor e{ExtractionOptions{}};
  Candidates c;
  const Status colour = e.Run(cv::Mat::zeros(10, 10, CV_8UC3), &c);
  EXPECT_FALSE(colour.ok());
  EXPECT_NE(colour.message().find("8-bit single-channel"), std::string::npos);
  EXPECT_FALSE(e.Run(cv::Mat(), &c).ok());
}

TEST(Extractor, OptionsValidation) {
  ExtractionOptions o;
  o.h_pixels = -1;
  EXPECT_FALSE(Extractor(o).Validate().ok());
  o = ExtractionOptions{};
  o.h_fraction = 0;
  EXPECT_FALSE(Extractor(o).Validate().ok());
  o = ExtractionOptions{};
  o.intra_h_growth = 1.0f;
  EXPECT_FALSE(Extractor(o).Validate().ok());
  o = ExtractionOptions{};
  o.geodesic.method = GeodesicMethod::kMorphological;
  o.geodesic.element_size = 2;
  const Status s = Extractor(o).Validate();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("structuring element"), std::string::npos);
}

TEST(Extractor, HandOffCarriesPositionsIntensitiesAndIndices) {
  const Figure f = DrawFigure("star");
  const Candidates c = Extract(f.mask);
  const FrameCandidates fc = c.ToFrameCandidates(7);
  EXPECT_EQ(fc.frame, 7);
  ASSERT_EQ(fc.candidates.size(), c.maxima.size());
  for (size_t i = 0; i < fc.candidates.size(); ++i) {
    const cv::Point p = c.contour[static_cast<size_t>(fc.candidates[i].contour_index)];
    EXPECT_EQ(fc.candidates[i].position.x, static_cast<float>(p.x));
    EXPECT_EQ(fc.candidates[i].position.y, static_cast<float>(p.y));
    EXPECT_GT(fc.candidates[i].intensity, 0.f);
  }
  EXPECT_NEAR(fc.silhouette_height, 0.7 * 240, 6);
}

TEST(Extractor, TimingsAreFilled) {
  const Figure f = DrawFigure("star");
  const Candidates c = Extract(f.mask);
  EXPECT_GT(c.timings.total_ms, 0);
  EXPECT_GE(c.timings.total_ms, c.timings.geodesic_ms);
}

}  // namespace
}  // namespace geomocap::features
