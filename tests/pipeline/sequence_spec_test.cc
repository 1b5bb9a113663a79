#include "geomocap/pipeline/sequence_spec.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "support/test_paths.h"

namespace geomocap::pipeline {
namespace {

namespace fs = std::filesystem;

StatusOr<std::vector<SequenceSpec>> Parse(const std::string& text, const std::string& name = "m.json") {
  return ParseSequenceManifest(text, name, "/base");
}

TEST(SequenceSpec, OneObjectWithEveryKey) {
  auto specs = Parse(R"({"name": "d1", "motion": "dodge", "views": "both", "size": [160, 120],
    "projection": "orthographic", "fps": 25, "frames": 50, "max_frames": 40, "seed": 7,
    "body": {"shape": "thin", "clothing": "loose", "height_m": 1.6},
    "camera": {"fill": 0.7, "distance_start": 1.0, "distance_end": 0.8, "fov_y_deg": 50, "pitch_deg": 5, "yaw_deg": -25},
    "start_frame": 12, "visibility_margin": 0.05,
    "noise": {"shadow": 0.5, "blocks": 1, "speckle": 0.2, "fragment": 0.1}, "rgb": true, "video": false})");
  ASSERT_TRUE(specs.ok()) << specs.status().message();
  ASSERT_EQ(specs->size(), 1u);
  const synth::SequenceOptions& o = (*specs)[0].options;
  EXPECT_EQ((*specs)[0].name, "d1");
  EXPECT_EQ(o.motion, "dodge");
  EXPECT_EQ(o.views, synth::ViewSet::kBoth);
  EXPECT_EQ(o.camera.image_size, cv::Size(160, 120));
  EXPECT_EQ(o.camera.projection, synth::Projection::kOrthographic);
  EXPECT_EQ(o.frame_rate_hz, 25);
  EXPECT_EQ(o.num_frames, 50);
  EXPECT_EQ(o.max_frames, 40);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.body.shape, synth::BodyShape::kThin);
  EXPECT_EQ(o.body.clothing, synth::Clothing::kLoose);
  EXPECT_DOUBLE_EQ(o.body.height_m, 1.6);
  EXPECT_FALSE(o.motion_camera_schedule);
  EXPECT_DOUBLE_EQ(o.camera.distance_factor_end, 0.8);
  EXPECT_DOUBLE_EQ(o.pitch_deg, 5);
  EXPECT_DOUBLE_EQ(o.yaw_deg, -25);
  EXPECT_EQ(o.start_frame, 12);
  EXPECT_DOUBLE_EQ(o.visibility_margin, 0.05);
  EXPECT_DOUBLE_EQ(o.noise.shadow.strength, 0.5);
  EXPECT_DOUBLE_EQ(o.noise.fragment.strength, 0.1);
  EXPECT_TRUE(o.rgb);
  EXPECT_FALSE(o.video);
}

TEST(SequenceSpec, ArraysSequencesKeyAndRelativePaths) {
  auto specs = Parse(R"({"sequences": [{"name": "a", "motion": "wave"},
                         {"name": "b", "bvh": "clips/x.bvh", "map": "/abs/map.json"}]})");
  ASSERT_TRUE(specs.ok()) << specs.status().message();
  ASSERT_EQ(specs->size(), 2u);
  EXPECT_EQ((*specs)[1].options.bvh_path, fs::path("/base/clips/x.bvh"));
  EXPECT_EQ((*specs)[1].options.bone_map_path, fs::path("/abs/map.json"));
  EXPECT_EQ((*specs)[0].options.camera.image_size, cv::Size(320, 240));  // default size
  EXPECT_DOUBLE_EQ((*specs)[0].options.visibility_margin, synth::kDefaultVisibilityMargin);
  EXPECT_EQ((*specs)[0].options.start_frame, 0);
}

TEST(SequenceSpec, CsvManifest) {
  auto specs = Parse("name,motion,width,height,shadow,rgb,start_frame,visibility_margin\nw1,wave,200,150,0.4,true,5,0.02\nw2,walk,,,,,,\n", "m.csv");
  ASSERT_TRUE(specs.ok()) << specs.status().message();
  ASSERT_EQ(specs->size(), 2u);
  EXPECT_EQ((*specs)[0].options.camera.image_size, cv::Size(200, 150));
  EXPECT_DOUBLE_EQ((*specs)[0].options.noise.shadow.strength, 0.4);
  EXPECT_TRUE((*specs)[0].options.rgb);
  EXPECT_EQ((*specs)[0].options.start_frame, 5);
  EXPECT_DOUBLE_EQ((*specs)[0].options.visibility_margin, 0.02);
  EXPECT_EQ((*specs)[1].options.motion, "walk");
  auto bad = Parse("name,motion,width\nw1,wave,wide\n", "m.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("m.csv:2: field 'width'"), std::string::npos) << bad.status().message();
}

TEST(SequenceSpec, ErrorsNameManifestAndField) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"motion": "wave"})", "m.json: name: missing"},
      {R"({"name": "../up", "motion": "wave"})", "name: '../up' is not a valid folder name"},
      {R"({"name": "a"})", "give exactly one of 'motion' and 'bvh'"},
      {R"({"name": "a", "motion": "wave", "bvh": "x.bvh"})", "give exactly one"},
      {R"({"name": "a", "bvh": "x.bvh"})", "map: a 'bvh' sequence needs its bone map"},
      {R"({"name": "a", "motion": "wave", "size": [10]})", "size: expected [width, height]"},
      {R"({"name": "a", "motion": "wave", "colour": 1})", "colour: unknown key"},
      {R"({"name": "a", "motion": "wave", "noise": {"shadow": 2}})", "noise.shadow: 2.000000 is outside [0"},
      {R"({"name": "a", "motion": "wave", "views": "top"})", "views: 'top' is not front, side or both"},
      {R"({"name": "a", "motion": "moonwalk"})", "motion 'moonwalk': unknown"},
      {R"([{"name": "a", "motion": "wave"}, {"name": "b", "motion": "wave", "fps": "fast"}])", "sequences[1].fps: expected a number"},
      {R"({"name": "a", "motion": "wave", "body": {"shape": "round"}})", "body.shape: 'round'"},
      {"{not json", "m.json: not valid JSON"},
      {R"({"name": "a", "motion": "wave", "profile": "../x"})", "profile: '../x' is not a profile name"},
      {R"({"name": "a", "motion": "wave", "visibility_margin": 0.7})", "visibility_margin: 0.700000 is outside [0"},
      {R"({"name": "a", "motion": "wave", "start_frame": -1})", "start_frame: -1 is outside [0"},
      {R"({"name": "a", "motion": "wave", "camera": {"yaw_deg": 200}})", "camera.yaw_deg: 200.000000 is outside"},
  };
  for (const auto& [text, expected] : cases) {
    auto r = Parse(text);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.status().message().find(expected), std::string::npos) << "message: " << r.status().message()
                                                                      << "\nexpected: " << expected;
  }
}

TEST(SequenceSpec, TrackingProfileDefaultsToBipedStanding) {
  auto r = Parse(R"([{"name": "a", "motion": "wave"}, {"name": "b", "motion": "wheelchair", "profile": "wheelchair"}])");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ((*r)[0].profile, "biped_standing");
  EXPECT_EQ((*r)[1].profile, "wheelchair");
}

TEST(SequenceSpec, LoadsFoldersAndRejectsDuplicateNames) {
  const fs::path dir = test::MakeTempDir("manifests");
  std::ofstream(dir / "a.json") << R"({"name": "one", "motion": "wave"})";
  std::ofstream(dir / "b.json") << R"([{"name": "two", "motion": "walk"}])";
  std::ofstream(dir / "notes.md") << "ignored";
  auto all = LoadSequenceSpecs({dir.string()});
  ASSERT_TRUE(all.ok()) << all.status().message();
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ((*all)[0].name, "one");
  std::ofstream(dir / "c.json") << R"({"name": "one", "motion": "dodge"})";
  auto dup = LoadSequenceSpecs({dir.string()});
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.status().message().find("sequence name 'one' is already used"), std::string::npos);
  auto missing = LoadSequenceSpecs({(dir / "nope.json").string()});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("nope.json"), std::string::npos);
  fs::remove_all(dir);
}

// The shipped benchmark manifests parse (their clips may be absent: that is checked at render).
TEST(SequenceSpec, ShippedBenchmarkManifestsParse) {
  auto all = LoadSequenceSpecs({(test::SourceDir() / "bench" / "sequences").string()});
  ASSERT_TRUE(all.ok()) << all.status().message();
  EXPECT_GE(all->size(), 8u);
  // The harder suite: at least 24 views, every one clean or noisy, cameras within 30 degrees.
  auto hard = LoadSequenceSpecs({(test::SourceDir() / "bench" / "sequences_hard").string()});
  ASSERT_TRUE(hard.ok()) << hard.status().message();
  int views = 0, noisy = 0;
  for (const SequenceSpec& s : *hard) {
    const int n = s.options.views == synth::ViewSet::kBoth ? 2 : 1;
    views += n;
    noisy += s.options.noise.IsIdentity() ? 0 : n;
    EXPECT_LE(std::abs(s.options.yaw_deg), 30) << s.name;
    EXPECT_LE(std::abs(s.options.pitch_deg), 30) << s.name;
  }
  EXPECT_GE(views, 24);
  EXPECT_GT(noisy, 0);
  EXPECT_LT(noisy, views);
}

}  // namespace
}  // namespace geomocap::pipeline
