// truth.json and region-mask readers: the happy path and every error path (the message names
// the file and the field or pixel).
#include "geomocap/eval/ground_truth.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>

#include "eval/truth_fixture.h"
#include "support/test_paths.h"

namespace geomocap::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(GroundTruth, LabelNamesFollowRegionBitOrder) {
  EXPECT_EQ(LabelIndex("head"), 0);
  EXPECT_EQ(LabelIndex("left_hand"), kLeftHand);
  EXPECT_EQ(LabelIndex("right_foot"), kRightFoot);
  EXPECT_EQ(LabelIndex("noise"), -1);
  EXPECT_EQ(LabelIndex(""), -1);
}

TEST(GroundTruth, ParsesTheDocumentedLayout) {
  std::vector<TruthFrame> frames = {test::StandardTruth(0), test::StandardTruth(1)};
  frames[1].visible[kRightHand] = false;
  frames[1].tips[kHead] = ImagePoint{1.25f, 2.5f};
  auto truth = ParseTruthJson(test::TruthJson(frames).dump(), "truth.json");
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  EXPECT_EQ(truth->view, "front");
  EXPECT_EQ(truth->image_width, test::kWidth);
  EXPECT_EQ(truth->image_height, test::kHeight);
  EXPECT_DOUBLE_EQ(truth->frame_rate_hz, 30.0);
  ASSERT_EQ(truth->frames.size(), 2u);
  EXPECT_EQ(truth->frames[1].frame, 1);
  EXPECT_FALSE(truth->frames[1].visible[kRightHand]);
  EXPECT_TRUE(truth->frames[1].visible[kLeftHand]);
  EXPECT_FLOAT_EQ(truth->frames[1].tips[kHead].x, 1.25f);
  EXPECT_FLOAT_EQ(truth->frames[1].tips[kHead].y, 2.5f);
  // The skeleton's joints, 2D and 3D, one per name.
  ASSERT_EQ(truth->joint_names, std::vector<std::string>{"hips"});
  ASSERT_EQ(truth->frames[1].joints_2d.size(), 1u);
  EXPECT_FLOAT_EQ(truth->frames[1].joints_2d[0].x, 20.0f);
  ASSERT_EQ(truth->frames[1].joints_3d.size(), 1u);
  EXPECT_DOUBLE_EQ(truth->frames[1].joints_3d[0][1], 0.95);
  // The body's role points, one per role name.
  ASSERT_EQ(truth->role_names, (std::vector<std::string>{"hips", "head_top"}));
  ASSERT_EQ(truth->frames[1].roles_3d.size(), 2u);
  EXPECT_DOUBLE_EQ(truth->frames[1].roles_3d[1][1], 1.75);
}

TEST(GroundTruth, Version2CarriesBothRulesAndTheClearance) {
  std::vector<TruthFrame> frames = {test::StandardTruth(0), test::StandardTruth(1)};
  frames[1].visible[kLeftHand] = false;
  frames[1].visible_overlap[kLeftHand] = true;  // laid against the body: overlap-visible only
  auto truth = ParseTruthJson(test::TruthJson(frames, 2).dump(), "truth.json");
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  EXPECT_EQ(truth->version, 2);
  EXPECT_EQ(truth->visibility, VisibilityRule::kProtrusion);
  EXPECT_STREQ(VisibilityRuleName(truth->visibility), "protrusion");
  EXPECT_DOUBLE_EQ(truth->visibility_margin, 0.03);
  EXPECT_TRUE(truth->has_visible_overlap);
  EXPECT_FALSE(truth->frames[1].visible[kLeftHand]);
  EXPECT_TRUE(truth->frames[1].visible_overlap[kLeftHand]);
  EXPECT_DOUBLE_EQ(truth->frames[1].clearance_px[kLeftHand], 0.0);
  EXPECT_DOUBLE_EQ(truth->frames[1].clearance_px[kHead], 10.0);
  EXPECT_DOUBLE_EQ(truth->frames[0].body_height_px, 30.0);

  // The new fields are optional: without them the overlap rule is unknown, so it mirrors
  // `visible`, and the clearance is NaN.
  nlohmann::json bare = test::TruthJson(frames, 2);
  bare.erase("visibility");
  for (auto& f : bare["frames"]) {
    f.erase("visible_overlap");
    f.erase("clearance_px");
    f.erase("body_height_px");
  }
  auto plain = ParseTruthJson(bare.dump(), "truth.json");
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  EXPECT_EQ(plain->visibility, VisibilityRule::kProtrusion);
  EXPECT_FALSE(plain->has_visible_overlap);
  EXPECT_FALSE(plain->frames[1].visible_overlap[kLeftHand]);
  EXPECT_TRUE(std::isnan(plain->frames[1].clearance_px[kLeftHand]));
  EXPECT_EQ(plain->frames[1].body_height_px, 0.0);
}

TEST(GroundTruth, Version1StillLoadsWithTheOverlapRule) {
  std::vector<TruthFrame> frames = {test::StandardTruth(0), test::StandardTruth(1)};
  frames[1].visible[kRightFoot] = false;
  auto truth = ParseTruthJson(test::TruthJson(frames, 1).dump(), "truth.json");
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  EXPECT_EQ(truth->version, 1);
  EXPECT_EQ(truth->visibility, VisibilityRule::kOverlap);
  EXPECT_STREQ(VisibilityRuleName(truth->visibility), "overlap");
  EXPECT_TRUE(truth->has_visible_overlap);
  // Version 1's "visible" is the overlap rule: both fields hold it.
  EXPECT_FALSE(truth->frames[1].visible[kRightFoot]);
  EXPECT_FALSE(truth->frames[1].visible_overlap[kRightFoot]);
  EXPECT_TRUE(truth->frames[1].visible_overlap[kHead]);
  EXPECT_TRUE(std::isnan(truth->frames[0].clearance_px[kHead]));
  // A version 1 header's "visibility" key (never written) is ignored rather than trusted.
  nlohmann::json j = test::TruthJson(frames, 1);
  j["visibility"] = {{"rule", "protrusion"}, {"margin", 0.2}};
  auto odd = ParseTruthJson(j.dump(), "truth.json");
  ASSERT_TRUE(odd.ok()) << odd.status().message();
  EXPECT_EQ(odd->visibility, VisibilityRule::kOverlap);
  EXPECT_EQ(odd->visibility_margin, 0.0);
}

TEST(GroundTruth, OptionalFieldsMayBeAbsentAndFramesMaySkip) {
  json j = test::TruthJson({test::StandardTruth(0), test::StandardTruth(5)});
  j.erase("view");
  j.erase("frame_rate_hz");
  j.erase("joint_names");
  auto truth = ParseTruthJson(j.dump(), "truth.json");
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  EXPECT_EQ(truth->view, "");
  EXPECT_EQ(truth->frame_rate_hz, 0.0);
  EXPECT_EQ(truth->frames[1].frame, 5);
}

struct BadTruth {
  std::string name;
  std::function<void(json*)> edit;
  std::string expected;  // substring of the message, after the file name
};

TEST(GroundTruth, EveryErrorNamesTheFileAndTheField) {
  const std::vector<BadTruth> cases = {
      {"top level", [](json* j) { *j = json::array(); }, "expected a JSON object"},
      {"no version", [](json* j) { j->erase("version"); }, "version: expected an integer"},
      {"version 3", [](json* j) { (*j)["version"] = 3; }, "version: 3 is not supported (expected 1 or 2)"},
      {"visibility", [](json* j) { (*j)["visibility"] = 0.03; }, "visibility: expected an object"},
      {"visibility rule", [](json* j) { (*j)["visibility"]["rule"] = "overlap"; }, "visibility.rule: expected \"protrusion\""},
      {"visibility margin", [](json* j) { (*j)["visibility"]["margin"] = 0.9; }, "visibility.margin: expected a number in [0, 0.5]"},
      {"overlap type", [](json* j) { (*j)["frames"][1]["visible_overlap"]["head"] = "yes"; },
       "frames[1].visible_overlap.head: expected true or false"},
      {"overlap missing", [](json* j) { (*j)["frames"][2]["visible_overlap"].erase("right_hand"); },
       "frames[2].visible_overlap.right_hand: missing"},
      {"overlap in some frames", [](json* j) { (*j)["frames"][1].erase("visible_overlap"); },
       "frames[1].visible_overlap: missing, unlike frames[0]"},
      {"clearance", [](json* j) { (*j)["frames"][0]["clearance_px"]["left_foot"] = -1; },
       "frames[0].clearance_px.left_foot: expected a non-negative number"},
      {"body height", [](json* j) { (*j)["frames"][2]["body_height_px"] = 0; }, "frames[2].body_height_px: expected a positive number"},
      {"overlap in version 1",
       [](json* j) {
         (*j)["version"] = 1;
         j->erase("visibility");
       },
       "frames[0].visible_overlap: not a version 1 field"},
      {"size", [](json* j) { (*j)["image_size"] = {40}; }, "image_size: expected [width, height]"},
      {"size zero", [](json* j) { (*j)["image_size"] = {0, 30}; }, "image_size"},
      {"rate", [](json* j) { (*j)["frame_rate_hz"] = "fast"; }, "frame_rate_hz: expected a positive number"},
      {"view", [](json* j) { (*j)["view"] = 3; }, "view: expected a string"},
      {"labels", [](json* j) { (*j)["labels"] = {"head"}; }, "labels: expected the five labels"},
      {"label order",
       [](json* j) { (*j)["labels"] = {"head", "right_hand", "left_hand", "left_foot", "right_foot"}; },
       "labels[1]: expected \"left_hand\""},
      {"no frames", [](json* j) { j->erase("frames"); }, "frames: expected an array"},
      {"empty frames", [](json* j) { (*j)["frames"] = json::array(); }, "frames: empty"},
      {"frame object", [](json* j) { (*j)["frames"][1] = 7; }, "frames[1]: expected an object"},
      {"frame number", [](json* j) { (*j)["frames"][1]["frame"] = 1.5; }, "frames[1].frame: expected a non-negative"},
      {"negative frame", [](json* j) { (*j)["frames"][0]["frame"] = -1; }, "frames[0].frame"},
      {"order", [](json* j) { (*j)["frames"][2]["frame"] = 1; }, "frames[2].frame: 1 does not follow frame 1"},
      {"tips", [](json* j) { (*j)["frames"][1].erase("tips"); }, "frames[1].tips: expected an object"},
      {"tip shape", [](json* j) { (*j)["frames"][0]["tips"]["left_hand"] = {1.0}; },
       "frames[0].tips.left_hand: expected [x, y]"},
      {"tip type", [](json* j) { (*j)["frames"][2]["tips"]["left_hand"] = {"a", 2}; },
       "frames[2].tips.left_hand: expected [x, y]"},
      {"tip missing", [](json* j) { (*j)["frames"][1]["tips"].erase("right_foot"); },
       "frames[1].tips.right_foot: missing"},
      {"visible", [](json* j) { (*j)["frames"][1].erase("visible"); }, "frames[1].visible: expected an object"},
      {"visible type", [](json* j) { (*j)["frames"][1]["visible"]["head"] = 1; },
       "frames[1].visible.head: expected true or false"},
      {"visible missing", [](json* j) { (*j)["frames"][2]["visible"].erase("left_foot"); },
       "frames[2].visible.left_foot: missing"},
      {"joint name", [](json* j) { (*j)["joint_names"] = {3}; }, "joint_names[0]: expected a string"},
      {"joints 2d count", [](json* j) { (*j)["frames"][1]["joints_2d"] = {{1.0, 2.0}, {3.0, 4.0}}; },
       "frames[1].joints_2d: expected 1 [x, y] points"},
      {"joints 3d shape", [](json* j) { (*j)["frames"][2]["joints_3d"] = {{1.0, 2.0}}; },
       "frames[2].joints_3d[0]: expected [x, y, z]"},
      {"roles 3d count", [](json* j) { (*j)["frames"][1]["roles_3d"] = {{1.0, 2.0, 3.0}}; },
       "frames[1].roles_3d: expected 2 [x, y, z] points, one per role name"},
      {"role names type", [](json* j) { (*j)["role_names"] = {"hips", 3}; }, "role_names[1]: expected a string"},
  };
  for (const BadTruth& c : cases) {
    json j = test::TruthJson({test::StandardTruth(0), test::StandardTruth(1), test::StandardTruth(2)});
    c.edit(&j);
    auto truth = ParseTruthJson(j.dump(), "view/truth.json");
    ASSERT_FALSE(truth.ok()) << c.name;
    EXPECT_EQ(truth.status().message().rfind("view/truth.json: ", 0), 0u) << c.name << ": " << truth.status().message();
    EXPECT_NE(truth.status().message().find(c.expected), std::string::npos)
        << c.name << ": " << truth.status().message();
  }
}

TEST(GroundTruth, SyntaxErrorsAreDataErrorsNotExceptions) {
  for (const std::string text : {"", "{", "{\"version\": 1,}", "nul"}) {
    auto truth = ParseTruthJson(text, "truth.json");
    ASSERT_FALSE(truth.ok()) << text;
    EXPECT_EQ(truth.status().code(), StatusCode::kDataError);
    EXPECT_NE(truth.status().message().find("truth.json: not valid JSON"), std::string::npos)
        << truth.status().message();
  }
}

TEST(GroundTruth, MissingFileIsNotFoundNamingThePath) {
  const fs::path dir = geomocap::test::MakeTempDir("eval-gt");
  auto truth = ReadTruthJson(dir);
  ASSERT_FALSE(truth.ok());
  EXPECT_EQ(truth.status().code(), StatusCode::kNotFound);
  EXPECT_NE(truth.status().message().find((dir / "truth.json").string()), std::string::npos);
  fs::remove_all(dir);
}

TEST(RegionMask, PathIsZeroPaddedToFiveDigits) {
  EXPECT_EQ(RegionMaskPath("v", 12), fs::path("v") / "regions" / "regions_00012.png");
}

TEST(RegionMask, RoundTripsThroughPng) {
  const fs::path dir = geomocap::test::MakeTempDir("eval-rm");
  const fs::path path = dir / "r.png";
  cv::Mat m = test::StandardRegionsMat();
  m.at<uint8_t>(5, 20) |= 1 << kLeftHand;  // overlapping regions keep both bits
  ASSERT_TRUE(cv::imwrite(path.string(), m));
  auto mask = ReadRegionMask(path, test::kWidth, test::kHeight);
  ASSERT_TRUE(mask.ok()) << mask.status().message();
  ASSERT_TRUE(mask->Validate());
  EXPECT_EQ(mask->at(20, 3), 1 << kHead);
  EXPECT_EQ(mask->at(20, 5), (1 << kHead) | (1 << kLeftHand));
  EXPECT_EQ(mask->at(35, 11), 1 << kLeftHand);
  EXPECT_EQ(mask->at(0, 0), 0);
  EXPECT_EQ(mask->at(-1, 3), 0);   // outside the image
  EXPECT_EQ(mask->at(40, 3), 0);
  fs::remove_all(dir);
}

TEST(RegionMask, ErrorsNameTheFile) {
  const fs::path dir = geomocap::test::MakeTempDir("eval-rm-bad");
  cv::imwrite((dir / "small.png").string(), cv::Mat::zeros(10, 10, CV_8UC1));
  cv::imwrite((dir / "colour.png").string(), cv::Mat::zeros(test::kHeight, test::kWidth, CV_8UC3));
  cv::Mat high = test::StandardRegionsMat();
  high.at<uint8_t>(7, 3) = 1 << 5;
  cv::imwrite((dir / "high.png").string(), high);
  std::ofstream(dir / "text.png") << "not a png";
  const std::pair<std::string, std::string> cases[] = {
      {"missing.png", "no such file"},
      {"small.png", "size 10x10 differs from truth.json image_size 40x30"},
      {"colour.png", "expected an 8-bit single-channel image"},
      {"high.png", "pixel (3, 7) has value 32"},
      {"text.png", "not a readable image"},
  };
  for (const auto& [file, expected] : cases) {
    auto mask = ReadRegionMask(dir / file, test::kWidth, test::kHeight);
    ASSERT_FALSE(mask.ok()) << file;
    EXPECT_NE(mask.status().message().find((dir / file).string()), std::string::npos) << mask.status().message();
    EXPECT_NE(mask.status().message().find(expected), std::string::npos) << mask.status().message();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::eval
