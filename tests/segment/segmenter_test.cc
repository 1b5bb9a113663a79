// Segmentation on scenes whose answer is known: the transform against its matrix definition, a
// moving textured square over a static noisy textured room, gradual lighting drift, a cast
// shadow, holes, the per-frame report, and bad input.
#include "geomocap/segment/segmenter.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace geomocap::segment {
namespace {

TEST(Wht4x4, EqualsTheMatrixProduct) {
  const double H[4][4] = {{1, 1, 1, 1}, {1, -1, 1, -1}, {1, 1, -1, -1}, {1, -1, -1, 1}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 255);
  for (int trial = 0; trial < 20; ++trial) {
    std::array<float, 16> in, out;
    for (float& v : in) v = u(rng);
    Wht4x4(in, &out);
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        double want = 0;
        for (int a = 0; a < 4; ++a) {
          for (int b = 0; b < 4; ++b) want += H[i][a] * static_cast<double>(in[static_cast<size_t>(a * 4 + b)]) * H[j][b];
        }
        EXPECT_NEAR(out[static_cast<size_t>(i * 4 + j)], want / 4, 1e-3) << i << "," << j;
      }
    }
  }
  // The DC coefficient is 4 x the mean; a constant block has no AC energy.
  std::array<float, 16> flat, out;
  flat.fill(10);
  Wht4x4(flat, &out);
  EXPECT_FLOAT_EQ(out[0], 40);
  for (size_t k = 1; k < 16; ++k) EXPECT_FLOAT_EQ(out[k], 0);
}

// The segmenter's decision variable, computed its fast way (the transform of the difference,
// vectorised rows), equals the definition: per block and channel, coefficients of frame and
// background each through Wht4x4, gain applied, DC weighted.
TEST(WhtBlockScores, EqualTheDefinitionBlockByBlock) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> u(0, 255);
  cv::Mat frame(22, 30, CV_8UC3), background(22, 30, CV_8UC3);  // not a multiple of 4: edges are left out
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols * 3; ++x) {
      background.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(u(rng));
      frame.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(u(rng) / 2 + 64);
    }
  }
  const double gain = 1.13, dc_weight = 0.5;
  cv::Mat scores;
  ASSERT_TRUE(WhtBlockScores(frame, background, gain, dc_weight, &scores).ok());
  ASSERT_EQ(scores.rows, 5);
  ASSERT_EQ(scores.cols, 7);
  for (int by = 0; by < scores.rows; ++by) {
    for (int bx = 0; bx < scores.cols; ++bx) {
      double want = 0;
      for (int ch = 0; ch < 3; ++ch) {
        std::array<float, 16> f, b, cf, cb;
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) {
            f[static_cast<size_t>(r * 4 + c)] = frame.at<cv::Vec3b>(by * 4 + r, bx * 4 + c)[ch];
            b[static_cast<size_t>(r * 4 + c)] = background.at<cv::Vec3b>(by * 4 + r, bx * 4 + c)[ch];
          }
        }
        Wht4x4(f, &cf);
        Wht4x4(b, &cb);
        for (size_t k = 0; k < 16; ++k) {
          want += (k == 0 ? dc_weight : 1.0) * std::abs(static_cast<double>(cf[k]) - gain * static_cast<double>(cb[k])) / 4;
        }
      }
      EXPECT_NEAR(scores.at<float>(by, bx), want / 3, 1e-3 * want + 1e-3) << "block " << bx << "," << by;
    }
  }
  // A uniform change of d grey levels scores dc_weight x d (the threshold's documented unit).
  cv::Mat flat(8, 8, CV_8UC3, cv::Scalar::all(100)), lit(8, 8, CV_8UC3, cv::Scalar::all(120));
  ASSERT_TRUE(WhtBlockScores(lit, flat, 1.0, dc_weight, &scores).ok());
  EXPECT_NEAR(scores.at<float>(0, 0), dc_weight * 20, 1e-4);
  EXPECT_FALSE(WhtBlockScores(lit, cv::Mat(8, 4, CV_8UC3), 1.0, dc_weight, &scores).ok());
}

// A textured room with sensor noise, and a textured square "person" moving across it.
struct Scene {
  cv::Mat room;
  std::mt19937 rng{11};
  explicit Scene(cv::Size size = {160, 120}) : room(size, CV_8UC3) {
    cv::Mat small(size.height / 8 + 1, size.width / 8 + 1, CV_8UC3);
    cv::randu(small, cv::Scalar(60, 60, 60), cv::Scalar(200, 200, 200));
    cv::resize(small, room, size, 0, 0, cv::INTER_LINEAR);
  }
  // `gain` scales the whole frame (lighting), `shadow` darkens a band under the square.
  cv::Mat Frame(cv::Rect person, double gain, cv::Mat* truth, double shadow = 0) {
    cv::Mat f;
    room.convertTo(f, CV_8UC3, gain);
    if (shadow > 0) {
      const cv::Rect band(person.x - 20, person.y + person.height, person.width + 40, 10);
      cv::Mat roi = f(band & cv::Rect(0, 0, f.cols, f.rows));
      roi.convertTo(roi, CV_8UC3, shadow);
    }
    // Stripes of two colours far from the room's greys.
    for (int y = person.y; y < person.y + person.height; ++y) {
      for (int x = person.x; x < person.x + person.width; ++x) {
        f.at<cv::Vec3b>(y, x) = ((x + y) / 4) % 2 ? cv::Vec3b(200, 40, 30) : cv::Vec3b(30, 160, 220);
      }
    }
    cv::Mat noise(f.size(), CV_16SC3);
    cv::randn(noise, 0, 2);
    cv::Mat g;
    f.convertTo(g, CV_16SC3);
    g += noise;
    g.convertTo(f, CV_8UC3);
    *truth = cv::Mat::zeros(f.size(), CV_8UC1);
    (*truth)(person).setTo(255);
    return f;
  }
};

std::vector<cv::Mat> EmptyFrames(Scene* scene, int n) {
  std::vector<cv::Mat> frames;
  cv::Mat t;
  for (int i = 0; i < n; ++i) frames.push_back(scene->Frame(cv::Rect(0, 0, 0, 0), 1.0, &t));
  return frames;
}

TEST(Segmenter, MovingSquareOnANoisyTexturedRoom) {
  for (Method m : {Method::kWht, Method::kNaive, Method::kMog2, Method::kKnn}) {
    Scene scene;
    SegmentOptions o;
    o.method = m;
    Segmenter seg(o);
    ASSERT_TRUE(seg.Validate().ok());
    ASSERT_TRUE(seg.LearnBackground(EmptyFrames(&scene, 15)).ok());
    double worst = 1;
    for (int i = 0; i < 30; ++i) {
      cv::Mat truth, mask;
      const cv::Mat f = scene.Frame(cv::Rect(20 + 3 * i, 30 + i, 37, 50), 1.0, &truth);
      FrameReport r;
      ASSERT_TRUE(seg.Apply(f, i, &mask, &r).ok());
      if (i >= 3) worst = std::min(worst, MaskIoU(mask, truth));
      EXPECT_FALSE(r.missing) << MethodName(m) << " frame " << i;
    }
    std::printf("%-6s worst IoU %.3f\n", MethodName(m).data(), worst);
    EXPECT_GT(worst, 0.95) << MethodName(m);
  }
}

TEST(Segmenter, GradualLightingDriftIsAbsorbed) {
  // 25 % brighter over 150 frames, with no person: nothing may become foreground. Without gain
  // compensation or adaptation, a static model would flag the whole room.
  Scene scene;
  Segmenter seg{SegmentOptions{}};
  ASSERT_TRUE(seg.LearnBackground(EmptyFrames(&scene, 10)).ok());
  long false_pixels = 0;
  for (int i = 0; i < 150; ++i) {
    cv::Mat truth, mask;
    const cv::Mat f = scene.Frame(cv::Rect(0, 0, 0, 0), 1.0 + 0.25 * i / 150.0, &truth);
    FrameReport r;
    ASSERT_TRUE(seg.Apply(f, i, &mask, &r).ok());
    false_pixels += cv::countNonZero(mask);
    if (i == 149) {
      // The gain carries the global change; the model keeps the room's own brightness.
      EXPECT_NEAR(r.gain, 1.25, 0.03);
    }
  }
  EXPECT_LT(false_pixels, 150L * 160 * 120 / 1000);
  // And a person still shows up afterwards.
  cv::Mat truth, mask;
  FrameReport r;
  ASSERT_TRUE(seg.Apply(scene.Frame(cv::Rect(50, 30, 37, 50), 1.25, &truth), 150, &mask, &r).ok());
  EXPECT_GT(MaskIoU(mask, truth), 0.9);
}

// Where a person and their cast shadow stood for a long time the model could not adapt; when
// they leave, that ground must not be taken for a person (no ghost), even after the light has
// changed meanwhile and even though the shadow itself was background.
TEST(Segmenter, NoGhostWhereAPersonAndTheirShadowStoodWhileTheLightChanged) {
  for (Method m : {Method::kWht, Method::kNaive}) {
    Scene scene;
    SegmentOptions o;
    o.method = m;
    o.cleanup.keep_largest = false;  // a ghost must not hide behind the person's larger blob
    Segmenter seg(o);
    ASSERT_TRUE(seg.LearnBackground(EmptyFrames(&scene, 10)).ok());
    const cv::Rect stay(60, 30, 30, 45), away(10, 10, 20, 30);
    cv::Mat truth, mask;
    FrameReport r;
    int i = 0;
    for (; i < 150; ++i) {  // 15 % darker over the stay, a shadow under the person throughout
      ASSERT_TRUE(seg.Apply(scene.Frame(stay, 1.0 - 0.15 * i / 150.0, &truth, /*shadow=*/0.6), i, &mask, &r).ok());
    }
    ASSERT_TRUE(seg.Apply(scene.Frame(away, 0.85, &truth), i, &mask, &r).ok());
    const cv::Rect ground = cv::Rect(stay.x - 20, stay.y, stay.width + 40, stay.height + 10);
    EXPECT_LT(cv::countNonZero(mask(ground)), ground.area() / 100)
        << MethodName(m) << ": a ghost of " << cv::countNonZero(mask(ground)) << " pixels where the person stood";
    EXPECT_GT(MaskIoU(mask, truth), 0.85) << MethodName(m);
  }
}

// A shadow band with a step edge on the textured floor: kWht's block test, and kGauss's floor
// texture darkened by one ratio (its soft-edged shadows: gauss_test.cc).
TEST(Segmenter, CastShadowIsSuppressed) {
  for (Method m : {Method::kGauss, Method::kWht}) {
    for (bool suppress : {false, true}) {
      Scene scene;
      SegmentOptions o;
      o.method = m;
      o.shadow.enabled = suppress;
      Segmenter seg(o);
      ASSERT_TRUE(seg.LearnBackground(EmptyFrames(&scene, 10)).ok());
      cv::Mat truth, mask;
      FrameReport r;
      const cv::Mat f = scene.Frame(cv::Rect(50, 20, 37, 50), 1.0, &truth, /*shadow=*/0.6);
      ASSERT_TRUE(seg.Apply(f, 0, &mask, &r).ok());
      const double iou = MaskIoU(mask, truth);
      if (suppress) {
        EXPECT_GT(iou, 0.93) << MethodName(m);
        EXPECT_GT(r.shadow_pixels, 300) << MethodName(m);
      } else {
        EXPECT_LT(iou, 0.85) << MethodName(m) << ": the shadow band joins the silhouette";
      }
    }
  }
}

TEST(Segmenter, LargeHolesStaySmallOnesAreFilledAndTheReportSaysWhatHappened) {
  Scene scene({200, 150});
  Segmenter seg{SegmentOptions{}};
  ASSERT_TRUE(seg.SetBackground(scene.room).ok());
  cv::Mat truth, mask;
  FrameReport r;
  // A ring: the person's arm on the hip leaves a real hole.
  cv::Mat f = scene.Frame(cv::Rect(60, 30, 60, 80), 1.0, &truth);
  scene.room(cv::Rect(75, 50, 30, 30)).copyTo(f(cv::Rect(75, 50, 30, 30)));
  scene.room(cv::Rect(70, 95, 2, 2)).copyTo(f(cv::Rect(70, 95, 2, 2)));  // a 4-pixel speck hole
  ASSERT_TRUE(seg.Apply(f, 0, &mask, &r).ok());
  EXPECT_EQ(mask.at<uint8_t>(65, 90), 0) << "the large hole is real";
  EXPECT_EQ(mask.at<uint8_t>(96, 71), 255) << "the speck is filled";
  EXPECT_FALSE(r.missing);
  EXPECT_FALSE(r.cut_by_border);
  // A second blob is dropped and counted.
  f = scene.Frame(cv::Rect(60, 30, 60, 80), 1.0, &truth);
  f(cv::Rect(150, 10, 12, 12)).setTo(cv::Scalar(250, 0, 250));
  ASSERT_TRUE(seg.Apply(f, 1, &mask, &r).ok());
  EXPECT_EQ(r.dropped_blobs, 1);
  EXPECT_EQ(mask.at<uint8_t>(15, 155), 0);
  // Cut by the border.
  ASSERT_TRUE(seg.Apply(scene.Frame(cv::Rect(0, 30, 40, 80), 1.0, &truth), 2, &mask, &r).ok());
  EXPECT_TRUE(r.cut_by_border);
  // Missing.
  ASSERT_TRUE(seg.Apply(scene.Frame(cv::Rect(0, 0, 0, 0), 1.0, &truth), 3, &mask, &r).ok());
  EXPECT_TRUE(r.missing);
  EXPECT_EQ(cv::countNonZero(mask), 0);
  // Merged: the person suddenly twice as large (someone walked in beside them).
  for (int i = 4; i < 12; ++i) ASSERT_TRUE(seg.Apply(scene.Frame(cv::Rect(60, 30, 30, 80), 1.0, &truth), i, &mask, &r).ok());
  EXPECT_FALSE(r.merged);
  ASSERT_TRUE(seg.Apply(scene.Frame(cv::Rect(60, 30, 70, 80), 1.0, &truth), 12, &mask, &r).ok());
  EXPECT_TRUE(r.merged);
}

TEST(Segmenter, BadInputNamesTheFrame) {
  Segmenter seg{SegmentOptions{}};
  cv::Mat mask;
  FrameReport r;
  const Status none = seg.Apply(cv::Mat(120, 160, CV_8UC3, cv::Scalar(0)), 4, &mask, &r);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("frame 4: no background"), std::string::npos) << none.message();
  ASSERT_TRUE(seg.SetBackground(cv::Mat(120, 160, CV_8UC3, cv::Scalar(90))).ok());
  const Status size = seg.Apply(cv::Mat(100, 160, CV_8UC3, cv::Scalar(0)), 7, &mask, &r);
  ASSERT_FALSE(size.ok());
  EXPECT_NE(size.message().find("frame 7: expected a 160x120 colour image, got 160x100"), std::string::npos) << size.message();
  EXPECT_FALSE(seg.Apply(cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)), 8, &mask, &r).ok());
  EXPECT_FALSE(seg.SetBackground(cv::Mat(120, 160, CV_8UC1)).ok());
  EXPECT_FALSE(seg.LearnBackground({}).ok());
  EXPECT_FALSE(seg.LearnBackground({cv::Mat(10, 10, CV_8UC3), cv::Mat(11, 10, CV_8UC3)}).ok());
  SegmentOptions bad;
  bad.shadow.min_ratio = 0.99;
  EXPECT_FALSE(Segmenter(bad).Validate().ok());
  Method m;
  EXPECT_TRUE(ParseMethod("mog2", &m));
  EXPECT_EQ(m, Method::kMog2);
  EXPECT_FALSE(ParseMethod("grabcut", &m));
}

TEST(MaskScores, IoUAndBoundaryF) {
  cv::Mat a = cv::Mat::zeros(100, 100, CV_8UC1), b = a.clone();
  a(cv::Rect(10, 10, 40, 40)).setTo(255);
  b(cv::Rect(10, 10, 40, 40)).setTo(255);
  EXPECT_DOUBLE_EQ(MaskIoU(a, b), 1.0);
  EXPECT_DOUBLE_EQ(BoundaryFScore(a, b), 1.0);
  cv::Mat c = cv::Mat::zeros(100, 100, CV_8UC1);
  c(cv::Rect(11, 10, 40, 40)).setTo(255);  // one pixel off: same outline within 2 px
  EXPECT_NEAR(MaskIoU(a, c), 39.0 / 41.0, 1e-9);
  EXPECT_DOUBLE_EQ(BoundaryFScore(a, c), 1.0);
  cv::Mat d = cv::Mat::zeros(100, 100, CV_8UC1);
  d(cv::Rect(60, 60, 20, 20)).setTo(255);
  EXPECT_DOUBLE_EQ(MaskIoU(a, d), 0.0);
  EXPECT_LT(BoundaryFScore(a, d), 0.05);
  const cv::Mat empty = cv::Mat::zeros(100, 100, CV_8UC1);
  EXPECT_DOUBLE_EQ(MaskIoU(empty, empty), 1.0);
  EXPECT_DOUBLE_EQ(BoundaryFScore(empty, a), 0.0);
}

}  // namespace
}  // namespace geomocap::segment
