// The part image that dresses the body: the same silhouette as the mask, the nearest part
// shown, hair on the head top, and a shade that darkens the limbs' sides.
#include "geomocap/synth/part_image.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synth_test_util.h"

namespace geomocap::synth {
namespace {

struct Parts {
  test::Rendered r;
  cv::Mat parts, shade;
};
Parts Render(const test::Angles& pose, const ViewOptions& view = test::kFront) {
  Parts p;
  p.r = test::RenderOne(test::Posed(pose), view);
  std::vector<Primitive> body;
  BuildBody(p.r.subject.roles, BodyOptions{}, &body);
  RasteriseParts(body, p.r.projected, p.r.camera, &p.parts, &p.shade);
  return p;
}

uint8_t Value(BodyPart part) { return static_cast<uint8_t>(static_cast<int>(part) + 1); }

TEST(PartImage, CoversExactlyTheSilhouette) {
  for (const ViewOptions& view : {test::kFront, test::kSide}) {
    const Parts p = Render({{"left_shoulder", {0, 0, 40}}}, view);
    cv::Mat labelled = p.parts > 0, lit = p.shade > 0, diff;
    cv::bitwise_xor(labelled, p.r.mask > 0, diff);
    EXPECT_EQ(cv::countNonZero(diff), 0) << view.name;
    cv::bitwise_xor(lit, p.r.mask > 0, diff);
    EXPECT_EQ(cv::countNonZero(diff), 0) << view.name;
    double lo = 0, hi = 0;
    cv::minMaxLoc(p.parts, &lo, &hi);
    EXPECT_LE(hi, kHairPartValue);
  }
}

TEST(PartImage, TheNearestPartIsShown) {
  // The T-pose with the right hand moved over the chest, 30 cm in front of it or behind it:
  // where the two overlap in the image, the nearer one shows.
  const test::Rendered r = test::RenderOne(test::Posed({}), test::kFront);
  std::vector<Primitive> body;
  BuildBody(r.subject.roles, BodyOptions{}, &body);
  const size_t hand = static_cast<size_t>(ExtremityPrimitive(Label::kRightHand));
  const Eigen::Vector3d chest = r.subject.roles[static_cast<size_t>(rig::BoneRole::kChest)];
  const Eigen::Vector3d toward_camera = (r.camera.position - chest).normalized();
  for (const double offset : {0.3, -0.3}) {
    std::vector<Primitive> moved = body;
    const Eigen::Vector3d shift = chest + offset * toward_camera - 0.5 * (body[hand].a + body[hand].b);
    moved[hand].a += shift;
    moved[hand].b += shift;
    std::vector<Primitive2D> projected;
    ProjectBody(moved, r.camera, &projected);
    cv::Mat parts, hand_only = cv::Mat::zeros(r.camera.image_size, CV_8UC1);
    RasteriseParts(moved, projected, r.camera, &parts);
    DrawPrimitive(projected[hand], 255, &hand_only);
    const int area = cv::countNonZero(hand_only);
    ASSERT_GT(area, 20);
    const int shown = cv::countNonZero(hand_only & (parts == Value(BodyPart::kRightHand)));
    if (offset > 0) {
      EXPECT_EQ(shown, area) << "in front of the chest, the whole hand shows";
    } else {
      EXPECT_EQ(shown, 0) << "behind the chest, none of it does";
    }
  }
  // Arms down by the sides in the front view: the upper arms show beside the chest.
  const Parts t = Render({});
  EXPECT_GT(cv::countNonZero(t.parts == Value(BodyPart::kLeftUpperArm)), 50);
  EXPECT_GT(cv::countNonZero(t.parts == Value(BodyPart::kChest)), 500);
}

TEST(PartImage, HairOnTheHeadTopAndShadeOnTheSides) {
  const Parts p = Render({});
  const int hair = cv::countNonZero(p.parts == kHairPartValue), face = cv::countNonZero(p.parts == Value(BodyPart::kHead));
  EXPECT_GT(hair, face) << "the cap is a little more than half the head";
  EXPECT_GT(face, hair / 4);
  // Every hair pixel lies above every face pixel's row band centre: the hair is on top.
  cv::Moments mh = cv::moments(p.parts == kHairPartValue, true), mf = cv::moments(p.parts == Value(BodyPart::kHead), true);
  EXPECT_LT(mh.m01 / mh.m00, mf.m01 / mf.m00);
  // Light from the front: a limb's middle is brighter than its edges, and nothing is below the ambient.
  double lo = 0, hi = 0;
  cv::minMaxLoc(p.shade, &lo, &hi, nullptr, nullptr, p.shade > 0);
  EXPECT_GE(lo, 255 * 0.35 - 1);
  EXPECT_GT(hi, 200);
  const cv::Mat thigh = p.parts == Value(BodyPart::kLeftThigh);
  const cv::Rect box = cv::boundingRect(thigh);
  const int y = box.y + box.height / 2;
  int first = -1, last = -1;
  for (int x = box.x; x < box.x + box.width; ++x) {
    if (!thigh.at<uint8_t>(y, x)) continue;
    if (first < 0) first = x;
    last = x;
  }
  ASSERT_GT(last - first, 6);
  const uint8_t middle = p.shade.at<uint8_t>(y, (first + last) / 2);
  EXPECT_GT(middle, p.shade.at<uint8_t>(y, last)) << "the side away from the light is darker";
}

}  // namespace
}  // namespace geomocap::synth
