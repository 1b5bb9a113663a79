// Segmentation scoring on constructed cases: a mask that loses one hand scores 0 for that hand
// and 100 for the others whatever its IoU; the percentile and the plate-difference reference.
#include "geomocap/evaluation/segmentation_eval.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomocap/synth/sequence.h"
#include "support/test_paths.h"

namespace geomocap::pipeline {
namespace {

namespace fs = std::filesystem;

TEST(SegmentationEval, TipInsideMaskMeasuresToTheNearestPixelCentre) {
  cv::Mat mask = cv::Mat::zeros(20, 20, CV_8UC1);
  mask.at<uint8_t>(10, 10) = 255;
  EXPECT_TRUE(TipInsideMask(mask, 10, 10, 0));
  EXPECT_TRUE(TipInsideMask(mask, 13, 10, 3));
  EXPECT_FALSE(TipInsideMask(mask, 13.01, 10, 3));
  EXPECT_TRUE(TipInsideMask(mask, 12.1, 12.1, 3));   // 2.97 px diagonally
  EXPECT_FALSE(TipInsideMask(mask, 12.2, 12.2, 3));  // 3.11 px
  // A tip just outside the image still finds the mask pixels at the border.
  mask.at<uint8_t>(0, 5) = 255;
  EXPECT_TRUE(TipInsideMask(mask, 5, -2, 3));
  EXPECT_FALSE(TipInsideMask(mask, 5, -4, 3));
  EXPECT_FALSE(TipInsideMask(mask, std::nan(""), 0, 3));
}

// A rendered view (jumping jacks: hands and feet stick out), its perfect masks, and a copy of
// them with the left hand cut away (its region grown by 5 px, so no pixel is left within 3 px
// of the fingertips).
class SegmentationEvalOnAView : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(geomocap::test::MakeTempDir("segmentation_eval"));
    synth::SequenceOptions o;
    o.motion = "jumping_jacks";
    o.camera.image_size = {320, 240};
    o.max_frames = 10;
    o.seed = 3;
    o.rgb = true;
    o.video = true;
    ASSERT_TRUE(synth::RenderSequence(o, *dir_ / "seq").ok());
    const fs::path view = *dir_ / "seq" / "front";
    fs::create_directories(*dir_ / "no_left_hand");
    for (int k = 0; k < 10; ++k) {
      char m[32], g[32];
      std::snprintf(m, sizeof m, "mask_%05d.png", k);
      std::snprintf(g, sizeof g, "regions_%05d.png", k);
      cv::Mat mask = cv::imread((view / "masks" / m).string(), cv::IMREAD_GRAYSCALE);
      const cv::Mat regions = cv::imread((view / "regions" / g).string(), cv::IMREAD_GRAYSCALE);
      cv::Mat hand = (regions & 2) > 0, grown;
      cv::dilate(hand, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, {11, 11}));
      mask.setTo(0, grown);
      cv::imwrite((*dir_ / "no_left_hand" / m).string(), mask);
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* SegmentationEvalOnAView::dir_ = nullptr;

TEST_F(SegmentationEvalOnAView, PerfectMasksScoreEverything) {
  const fs::path view = *dir_ / "seq" / "front";
  auto r = EvaluateSegmentation(view, (view / "masks").string(), {});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->frames, 10);
  EXPECT_DOUBLE_EQ(r->mean_iou, 1);
  EXPECT_DOUBLE_EQ(r->p5_iou, 1);
  EXPECT_DOUBLE_EQ(r->mean_boundary_f, 1);
  EXPECT_GT(r->tips.visible, 30);
  EXPECT_DOUBLE_EQ(r->tips.inside_percent, 100);
  EXPECT_TRUE(r->warnings.empty());
}

TEST_F(SegmentationEvalOnAView, AMaskWithoutTheLeftHandScoresZeroForItAndAllForTheOthers) {
  const fs::path view = *dir_ / "seq" / "front";
  auto r = EvaluateSegmentation(view, (*dir_ / "no_left_hand").string(), {});
  ASSERT_TRUE(r.ok()) << r.status().message();
  const TipShare& left = r->labels[eval::kLeftHand];
  ASSERT_GT(left.visible, 5) << "the left hand sticks out in most frames";
  EXPECT_EQ(left.inside, 0);
  EXPECT_DOUBLE_EQ(left.inside_percent, 0);
  for (int k : {eval::kHead, eval::kRightHand, eval::kLeftFoot, eval::kRightFoot}) {
    const TipShare& t = r->labels[static_cast<size_t>(k)];
    EXPECT_GT(t.visible, 0) << eval::kLabelNames[static_cast<size_t>(k)];
    EXPECT_DOUBLE_EQ(t.inside_percent, 100) << eval::kLabelNames[static_cast<size_t>(k)];
  }
  // The silhouette measures barely notice: a hand is a few per cent of the area.
  EXPECT_GT(r->mean_iou, 0.95);
  EXPECT_LT(r->mean_iou, 1);
  EXPECT_LE(r->p5_iou, r->mean_iou);
  EXPECT_GE(r->p5_iou, r->min_iou);
  const double expected_overall = 100.0 * static_cast<double>(r->tips.visible - left.visible) / static_cast<double>(r->tips.visible);
  EXPECT_NEAR(r->tips.inside_percent, expected_overall, 1e-9);
  // The formats carry the same numbers; tips first in the table.
  const std::string md = FormatSegmentationMarkdown(*r, {});
  EXPECT_NE(md.find("| masks | frames | tips inside % (3 px) | mean IoU | p5 IoU | min IoU |"), std::string::npos) << md;
  EXPECT_NE(md.find("| left_hand | " + std::to_string(left.visible) + " | 0 | 0.0 |"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(FormatSegmentationJson(*r, {}));
  EXPECT_DOUBLE_EQ(j["labels"]["left_hand"]["inside_percent"].get<double>(), 0);
  EXPECT_DOUBLE_EQ(j["tips_inside_percent"].get<double>(), r->tips.inside_percent);
  ASSERT_EQ(j["per_frame"].size(), 10u);
  // A larger tolerance reaches the wrist left behind.
  SegmentationEvalOptions wide;
  wide.tip_tolerance_px = 40;
  auto w = EvaluateSegmentation(view, (*dir_ / "no_left_hand").string(), wide);
  ASSERT_TRUE(w.ok());
  EXPECT_GT(w->labels[eval::kLeftHand].inside, 0);
}

TEST_F(SegmentationEvalOnAView, FewerMasksWarnAndBadInputsNameTheFile) {
  const fs::path view = *dir_ / "seq" / "front";
  auto some = EvaluateSegmentation(view, (view / "masks" / "mask_0000[0-4].png").string(), {});
  ASSERT_TRUE(some.ok()) << some.status().message();
  EXPECT_EQ(some->frames, 5);
  ASSERT_EQ(some->warnings.size(), 1u);
  EXPECT_NE(some->warnings[0].find("5 frame(s)"), std::string::npos) << some->warnings[0];
  const fs::path bad = *dir_ / "bad";
  fs::create_directories(bad);
  cv::imwrite((bad / "mask_00099.png").string(), cv::Mat::zeros(240, 320, CV_8UC1));
  auto missing = EvaluateSegmentation(view, bad.string(), {});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("frame 99 is not in"), std::string::npos) << missing.status().message();
  fs::remove(bad / "mask_00099.png");
  cv::imwrite((bad / "mask_00001.png").string(), cv::Mat::zeros(120, 160, CV_8UC1));
  auto small = EvaluateSegmentation(view, bad.string(), {});
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.status().message().find("size 160x120 differs"), std::string::npos) << small.status().message();
  SegmentationEvalOptions negative;
  negative.tip_tolerance_px = -1;
  EXPECT_FALSE(EvaluateSegmentation(view, (view / "masks").string(), negative).ok());
}

TEST_F(SegmentationEvalOnAView, PlateDifferenceReferenceWritesEveryFrame) {
  const fs::path view = *dir_ / "seq" / "front";
  auto n = WritePlateDifferenceMasks(view, *dir_ / "plate", {});
  ASSERT_TRUE(n.ok()) << n.status().message();
  EXPECT_EQ(*n, 10);
  auto r = EvaluateSegmentation(view, (*dir_ / "plate").string(), {});
  ASSERT_TRUE(r.ok()) << r.status().message();
  // The abstract figure in strong colours over the muted room: the simplest segmenter finds it.
  EXPECT_GT(r->mean_iou, 0.8);
  // No video: an error naming the folder, and no folder left behind.
  auto none = WritePlateDifferenceMasks(*dir_ / "seq", *dir_ / "plate2", {});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("no video.avi"), std::string::npos) << none.status().message();
  EXPECT_FALSE(fs::exists(*dir_ / "plate2"));
}

TEST(PlateDifference, ThresholdThenThreeByThreeOpening) {
  const cv::Mat plate(40, 40, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat frame = plate.clone();
  frame(cv::Rect(5, 5, 6, 6)).setTo(cv::Scalar(100, 141, 100));     // one channel 41 away: person
  frame(cv::Rect(20, 20, 2, 2)).setTo(cv::Scalar(200, 200, 200));   // 2x2: removed by the opening
  frame(cv::Rect(25, 5, 8, 8)).setTo(cv::Scalar(120, 120, 120));    // 20 away: below the threshold
  frame(cv::Rect(5, 25, 6, 6)).setTo(cv::Scalar(130, 100, 100));    // exactly 30: not above it
  cv::Mat mask;
  ASSERT_TRUE(PlateDifferenceMask(frame, plate, {}, &mask).ok());
  cv::Mat expected = cv::Mat::zeros(40, 40, CV_8UC1);
  expected(cv::Rect(5, 5, 6, 6)).setTo(255);
  EXPECT_EQ(cv::norm(mask, expected, cv::NORM_INF), 0);
  EXPECT_FALSE(PlateDifferenceMask(frame, cv::Mat(10, 10, CV_8UC3), {}, &mask).ok());
  PlateDifferenceOptions bad;
  bad.threshold = 0;
  EXPECT_FALSE(PlateDifferenceMask(frame, plate, bad, &mask).ok());
}

}  // namespace
}  // namespace geomocap::pipeline
