// The per-pixel Gaussian method on the hard cases it exists for, on constructed frames whose
// answer is known: a limb the colour of the wall behind it, a hand cut off by a camouflaged
// band, a lighting ramp, a cast shadow on a textured floor, a camera shaking by a pixel.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomocap/segment/segmenter.h"

namespace geomocap::segment {
namespace {

// A mottled beige wall over a tiled floor, 160 x 120.
cv::Mat Room(uint64_t seed) {
  const cv::Size size(160, 120);
  cv::RNG rng(seed);
  cv::Mat mottle(size.height / 6 + 1, size.width / 6 + 1, CV_32FC1);
  rng.fill(mottle, cv::RNG::NORMAL, 0, 5);
  cv::resize(mottle, mottle, size, 0, 0, cv::INTER_CUBIC);
  cv::Mat room(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const float m = mottle.at<float>(y, x);
      const bool floor = y >= 90;
      const bool line = floor && (x % 20 < 1 || (y - 90) % 10 < 1);
      const cv::Vec3f base = floor ? cv::Vec3f(150, 155, 160) : cv::Vec3f(170, 198, 222);
      const float v = line ? -30.f : m;
      room.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(base[0] + v), cv::saturate_cast<uint8_t>(base[1] + v),
                                           cv::saturate_cast<uint8_t>(base[2] + v));
    }
  }
  return room;
}

// Gain, then Gaussian sensor noise of 2 grey levels.
cv::Mat Expose(const cv::Mat& scene, double gain, std::mt19937* rng) {
  cv::Mat f;
  scene.convertTo(f, CV_32FC3, gain);
  std::normal_distribution<float> n(0, 2);
  for (int y = 0; y < f.rows; ++y) {
    float* p = f.ptr<float>(y);
    for (int x = 0; x < f.cols * 3; ++x) p[x] += n(*rng);
  }
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

// A figure: a torso of a colour far from the wall's, legs, and a raised arm whose colour is the
// wall's plus `arm_offset` grey levels (a forearm of skin before a beige wall); `gap` columns of
// the arm next to the torso are left as wall (a camouflaged band cutting the hand off).
struct Figure {
  cv::Rect torso{70, 30, 20, 35};
  cv::Rect arm{90, 34, 40, 6};
  cv::Rect legs{72, 65, 16, 25};
  cv::Point arm_tip() const { return {arm.x + arm.width - 1, arm.y + arm.height / 2}; }
};

cv::Mat Draw(const cv::Mat& room, const Figure& fig, double arm_offset, int gap, cv::Mat* truth) {
  cv::Mat f = room.clone();
  f(fig.torso).setTo(cv::Scalar(60, 40, 150));
  f(fig.legs).setTo(cv::Scalar(110, 60, 30));
  for (int y = fig.arm.y; y < fig.arm.y + fig.arm.height; ++y) {
    for (int x = fig.arm.x + gap; x < fig.arm.x + fig.arm.width; ++x) {
      cv::Vec3b& p = f.at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch) p[ch] = cv::saturate_cast<uint8_t>(170 + 28 * (ch == 1) + 52 * (ch == 2) + arm_offset);
    }
  }
  *truth = cv::Mat::zeros(f.size(), CV_8UC1);
  (*truth)(fig.torso).setTo(255);
  (*truth)(fig.legs).setTo(255);
  (*truth)(fig.arm).setTo(255);
  return f;
}

// A shadow on the floor (y >= 90), 0.6 of the light, an ellipse about `centre`: soft-edged, or
// hard (a step). Not over the person.
void AddShadow(cv::Point centre, bool soft, const cv::Mat& truth, cv::Mat* scene) {
  cv::Mat shade(scene->size(), CV_32FC1, cv::Scalar(0));
  cv::ellipse(shade, centre, cv::Size(40, 6), 0, 0, 360, cv::Scalar(1), -1);
  if (soft) cv::GaussianBlur(shade, shade, cv::Size(0, 0), 1.5);
  for (int y = 90; y < scene->rows; ++y) {
    for (int x = 0; x < scene->cols; ++x) {
      if (truth.at<uint8_t>(y, x)) continue;
      cv::Vec3b& p = scene->at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch) p[ch] = cv::saturate_cast<uint8_t>(p[ch] * (1 - 0.4 * static_cast<double>(shade.at<float>(y, x))));
    }
  }
}

double DistanceToMask(const cv::Mat& mask, cv::Point p) {
  double best = 1e9;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<uint8_t>(y, x)) best = std::min(best, std::hypot(x - p.x, y - p.y));
    }
  }
  return best;
}

TEST(Gauss, KeepsALimbTheColourOfTheWallBehindIt) {
  const cv::Mat room = Room(1);
  std::mt19937 rng(3);
  for (Method m : {Method::kGauss, Method::kWht}) {
    SegmentOptions o;
    o.method = m;
    Segmenter seg(o);
    ASSERT_TRUE(seg.SetBackground(room).ok());
    Figure fig;
    double worst_tip = 0, worst_iou = 1;
    for (int i = 0; i < 20; ++i) {
      fig.torso.x = 60 + i;
      fig.legs.x = 62 + i;
      fig.arm.x = 80 + i;
      cv::Mat truth, mask;
      FrameReport r;
      ASSERT_TRUE(seg.Apply(Expose(Draw(room, fig, /*arm_offset=*/14, /*gap=*/0, &truth), 1.0, &rng), i, &mask, &r).ok());
      worst_tip = std::max(worst_tip, DistanceToMask(mask, fig.arm_tip()));
      worst_iou = std::min(worst_iou, MaskIoU(mask, truth));
    }
    std::printf("%-5s arm 14 grey levels off a wall mottled by 5: worst tip distance %.1f px, worst IoU %.3f\n", MethodName(m).data(),
                worst_tip, worst_iou);
    if (m == Method::kGauss) {
      EXPECT_LE(worst_tip, 3.0);
      EXPECT_GT(worst_iou, 0.9);
    }
  }
}

TEST(Gauss, JoinsAHandCutOffByACamouflagedBand) {
  const cv::Mat room = Room(2);
  std::mt19937 rng(4);
  SegmentOptions o;
  o.method = Method::kGauss;
  Segmenter seg(o);
  ASSERT_TRUE(seg.SetBackground(room).ok());
  Figure fig;
  fig.arm.height = 8;
  cv::Mat truth, mask;
  FrameReport r;
  // The hand 30 grey levels off the wall (clearly seen), a 6-pixel band next to the torso
  // exactly the wall (nothing to see), within the gap allowed (0.15 of the 60-pixel figure).
  o.cleanup.join_gap = 0.15;
  seg = Segmenter(o);
  ASSERT_TRUE(seg.SetBackground(room).ok());
  ASSERT_TRUE(seg.Apply(Expose(Draw(room, fig, /*arm_offset=*/30, /*gap=*/6, &truth), 1.0, &rng), 0, &mask, &r).ok());
  EXPECT_LE(DistanceToMask(mask, fig.arm_tip()), 1.0);
  EXPECT_EQ(r.joined_blobs, 1);
  // Off, the hand is dropped with the other small blobs.
  o.cleanup.join_gap = 0;
  Segmenter apart(o);
  ASSERT_TRUE(apart.SetBackground(room).ok());
  ASSERT_TRUE(apart.Apply(Expose(Draw(room, fig, 30, 6, &truth), 1.0, &rng), 0, &mask, &r).ok());
  EXPECT_GT(DistanceToMask(mask, fig.arm_tip()), 20.0);
  EXPECT_EQ(r.joined_blobs, 0);
}

TEST(Gauss, FollowsALightingRampOfFifteenPercentASecond) {
  const cv::Mat room = Room(3);
  std::mt19937 rng(5);
  SegmentOptions o;
  o.method = Method::kGauss;
  Segmenter seg(o);
  ASSERT_TRUE(seg.SetBackground(room).ok());
  Figure fig;
  double worst = 1;
  long false_pixels = 0;
  for (int i = 0; i < 60; ++i) {  // 2 s at 30 fps: the light 30 % brighter at the end
    fig.torso.x = 40 + i;
    fig.legs.x = 42 + i;
    fig.arm.x = 60 + i;
    cv::Mat truth, mask;
    FrameReport r;
    ASSERT_TRUE(seg.Apply(Expose(Draw(room, fig, 40, 0, &truth), 1.0 + 0.15 * i / 30.0, &rng), i, &mask, &r).ok());
    worst = std::min(worst, MaskIoU(mask, truth));
    cv::Mat outside = mask & ~truth;
    false_pixels += cv::countNonZero(outside);
  }
  EXPECT_GT(worst, 0.9);
  EXPECT_LT(false_pixels, 60 * 40);  // under 40 pixels a frame, outline jitter included
}

TEST(Gauss, ACastShadowOnATexturedFloorIsNotThePerson) {
  const cv::Mat room = Room(4);
  std::mt19937 rng(6);
  SegmentOptions o;
  o.method = Method::kGauss;
  Segmenter seg(o);
  ASSERT_TRUE(seg.SetBackground(room).ok());
  Figure fig;
  cv::Mat truth, mask;
  FrameReport r;
  cv::Mat scene = Draw(room, fig, 40, 0, &truth);
  AddShadow(cv::Point(80, 91), /*soft=*/true, truth, &scene);
  // Two frames: the second has the previous silhouette.
  ASSERT_TRUE(seg.Apply(Expose(scene, 1.0, &rng), 0, &mask, &r).ok());
  ASSERT_TRUE(seg.Apply(Expose(scene, 1.0, &rng), 1, &mask, &r).ok());
  const cv::Mat shadow_pixels = mask & ~truth;
  EXPECT_LT(cv::countNonZero(shadow_pixels), 40);
  EXPECT_GT(MaskIoU(mask, truth), 0.9);
  EXPECT_GT(r.shadow_pixels, 100);
}

// A hard-edged shadow (a small light) ends in a step, like a dark shoe of the floor's colour
// does; the shadow darkens the floor's mottle and tiles by one ratio, the shoe hides them. Both
// on the same frame, of about the same darkening; the shadow away from the shoes (one touching
// them would take them with it: gauss.cc, RemoveShadows).
TEST(Gauss, AHardShadowIsNotThePersonADarkShoeOfTheFloorsColourIs) {
  const cv::Mat room = Room(5);
  std::mt19937 rng(7);
  SegmentOptions o;
  o.method = Method::kGauss;
  Segmenter seg(o);
  ASSERT_TRUE(seg.SetBackground(room).ok());
  Figure fig;
  fig.legs.height = 33;  // standing on the floor (y >= 90) up to y 97
  cv::Mat truth, mask;
  FrameReport r;
  cv::Mat scene = Draw(room, fig, 40, 0, &truth);
  const cv::Rect shoes(fig.legs.x - 2, 92, fig.legs.width + 4, 6);
  truth(shoes).setTo(255);
  // The shoes: plain, 0.55 of the floor's base colour (its chromaticity).
  scene(shoes).setTo(cv::Scalar(0.55 * 150, 0.55 * 155, 0.55 * 160));
  AddShadow(cv::Point(40, 104), /*soft=*/false, truth, &scene);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(seg.Apply(Expose(scene, 1.0, &rng), i, &mask, &r).ok());
  const double shoes_kept = cv::countNonZero(mask(shoes)) / static_cast<double>(shoes.area());
  const int shadow_kept = cv::countNonZero(mask & ~truth);
  std::printf("shoes kept %.1f %%, shadow pixels kept %d, IoU %.3f\n", 100 * shoes_kept, shadow_kept, MaskIoU(mask, truth));
  EXPECT_GT(shoes_kept, 0.9);
  EXPECT_LT(shadow_kept, 40);
  EXPECT_GT(MaskIoU(mask, truth), 0.9);
}

TEST(Gauss, APlateOffByOnePixelIsNotThePerson) {
  // The camera moved by a pixel since the plate was taken: every edge of the room changes.
  const cv::Mat room = Room(5);
  cv::Mat shifted;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 1, 0, 1, 0);
  cv::warpAffine(room, shifted, shift, room.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  std::mt19937 rng(7);
  for (Method m : {Method::kGauss, Method::kNaive}) {
    SegmentOptions o;
    o.method = m;
    o.cleanup.keep_largest = false;  // count every false pixel
    Segmenter seg(o);
    ASSERT_TRUE(seg.SetBackground(room).ok());
    cv::Mat mask;
    FrameReport r;
    ASSERT_TRUE(seg.Apply(Expose(shifted, 1.0, &rng), 0, &mask, &r).ok());
    std::printf("%-5s plate off by 1 px: %d false pixels\n", MethodName(m).data(), cv::countNonZero(mask));
    if (m == Method::kGauss) {
      EXPECT_LT(cv::countNonZero(mask), 20);
    }
  }
}

TEST(Gauss, MeasuresTheSensorNoise) {
  const cv::Mat room = Room(6);
  for (double sigma : {1.0, 4.0}) {
    std::mt19937 rng(8);
    SegmentOptions o;
    o.method = Method::kGauss;
    Segmenter seg(o);
    ASSERT_TRUE(seg.SetBackground(room).ok());
    cv::Mat f;
    room.convertTo(f, CV_32FC3);
    std::normal_distribution<float> n(0, static_cast<float>(sigma));
    for (int y = 0; y < f.rows; ++y) {
      for (int x = 0; x < f.cols * 3; ++x) f.ptr<float>(y)[x] += n(rng);
    }
    f.convertTo(f, CV_8UC3);
    cv::Mat mask;
    FrameReport r;
    ASSERT_TRUE(seg.Apply(f, 0, &mask, &r).ok());
    EXPECT_NEAR(r.noise_sigma, sigma, 0.25 * sigma + 0.3);
    EXPECT_EQ(cv::countNonZero(mask), 0);
  }
}

// Sensor noise of 2 grey levels passes the sparse look's hit threshold at one grid pixel in 14
// all over the frame; the region decided pixel by pixel must still be the person's, and follow
// them when they jump away from where they were.
TEST(Gauss, DecidesPixelByPixelOnlyWhereThePersonCanBe) {
  cv::Mat room;
  cv::resize(Room(7), room, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
  std::mt19937 rng(9);
  SegmentOptions o;
  o.method = Method::kGauss;
  Segmenter seg(o);
  ASSERT_TRUE(seg.SetBackground(room).ok());
  for (int i = 0; i < 6; ++i) {
    // Frames 0-2 on the left, then a jump of 200 px to the right.
    const cv::Rect person(i < 3 ? 100 : 300, 150, 60, 180);
    cv::Mat scene = room.clone();
    scene(person).setTo(cv::Scalar(60, 40, 150));
    cv::Mat mask;
    FrameReport r;
    ASSERT_TRUE(seg.Apply(Expose(scene, 1.0, &rng), i, &mask, &r).ok());
    EXPECT_EQ(r.decided & person, person) << "frame " << i;
    const double share = static_cast<double>(r.decided.area()) / (640.0 * 480.0);
    cv::Mat truth = cv::Mat::zeros(room.size(), CV_8UC1);
    truth(person).setTo(255);
    const double iou = MaskIoU(mask, truth);
    std::printf("frame %d: decided %d x %d px, %.1f %% of the frame, IoU %.3f\n", i, r.decided.width, r.decided.height, 100 * share, iou);
    // The person's box (30 % of it a margin), and after the jump the last box too (the person
    // might have stayed there).
    EXPECT_LT(share, i == 3 ? 0.4 : 0.15) << "frame " << i;
    EXPECT_GT(iou, 0.95) << "frame " << i;
  }
}

TEST(Gauss, OptionsAreValidated) {
  SegmentOptions o;
  o.method = Method::kGauss;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.gauss.grow_sigmas = 9;  // above the seed threshold
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("gauss."), std::string::npos) << why;
  o = SegmentOptions{};
  o.gauss.min_noise = 0;
  EXPECT_FALSE(o.IsValid(&why));
  o = SegmentOptions{};
  o.cleanup.join_gap = 2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("join_gap"), std::string::npos) << why;
  Method m;
  ASSERT_TRUE(ParseMethod("gauss", &m));
  EXPECT_EQ(m, Method::kGauss);
}

}  // namespace
}  // namespace geomocap::segment
