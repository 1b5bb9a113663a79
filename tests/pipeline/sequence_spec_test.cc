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

TEST(SequenceSpec, TheHardSegmentationSuiteIsDressedCamouflagedAndLossy) {
  auto hard = LoadSequenceSpecs({(test::SourceDir() / "bench" / "segmentation_hard").string()});
  ASSERT_TRUE(hard.ok()) << hard.status().message();
  EXPECT_GE(hard->size(), 10u);
  int dressed = 0, camouflaged = 0, lossy = 0, large = 0;
  for (const SequenceSpec& s : *hard) {
    EXPECT_TRUE(s.options.rgb && s.options.video) << s.name;
    dressed += s.options.appearance.skin != synth::SkinTone::kNone ? 1 : 0;
    camouflaged += s.options.appearance.camouflage >= 0.5 ? 1 : 0;
    lossy += s.options.codec != synth::VideoFormat::kFfv1 ? 1 : 0;
    large += s.options.camera.image_size == cv::Size(640, 480) ? 1 : 0;
  }
  EXPECT_EQ(dressed, static_cast<int>(hard->size()));
  EXPECT_GE(camouflaged, 5);
  EXPECT_GE(lossy, 2);
  EXPECT_GE(large, 10);
}

TEST(SequenceSpec, AppearanceCodecAndYawKeys) {
  auto specs = Parse(R"({"name": "h", "motion": "wave", "rgb": true, "video": true, "codec": "mjpg", "mjpg_quality": 40,
    "camera": {"yaw_deg": 25, "pitch_deg": -10},
    "appearance": {"wall": "beige", "floor": "wood", "wall_objects": 3, "floor_tile_px": 64, "wall_texture_px": 10,
                   "skin": "tan", "sleeves": "long", "camouflage": 0.7, "skin_camouflage": 0.9, "shading": 0.2,
                   "shirt": {"colour": "red", "pattern": "checks", "camouflage": 0.2},
                   "trousers": {"colour": "#c8c8c0", "camouflage_toward": "wall"}, "shoes": {"colour": "auto"},
                   "hair": "none", "pattern_period_px": 6, "sensor_noise": 4,
                   "drift": {"amplitude": 0.02, "period_frames": 100, "rate_per_s": -0.12, "shape": "triangle",
                             "gain_min": 0.7, "gain_max": 1.2, "gradient": 0.1, "gradient_turn_deg_per_s": 30},
                   "shadow": {"strength": 0.8, "ratio": 0.55, "softness_px": 4, "behind": 1, "reach_px": 60,
                              "depth_px": 16, "light_side": -0.2},
                   "shake_px": 1.5}})");
  ASSERT_TRUE(specs.ok()) << specs.status().message();
  const synth::SequenceOptions& o = (*specs)[0].options;
  EXPECT_EQ(o.codec, synth::VideoFormat::kMjpg);
  EXPECT_EQ(o.mjpg_quality, 40);
  EXPECT_DOUBLE_EQ(o.yaw_deg, 25);
  EXPECT_DOUBLE_EQ(o.pitch_deg, -10);
  const synth::AppearanceOptions& a = o.appearance;
  EXPECT_EQ(a.wall, synth::WallPreset::kBeige);
  EXPECT_EQ(a.floor, synth::FloorPreset::kWood);
  EXPECT_EQ(a.wall_objects, 3);
  EXPECT_EQ(a.floor_tile_px, 64);
  EXPECT_EQ(a.wall_texture_px, 10);
  EXPECT_EQ(a.skin, synth::SkinTone::kTan);
  EXPECT_TRUE(a.long_sleeves);
  EXPECT_TRUE(a.bald);
  EXPECT_DOUBLE_EQ(a.camouflage, 0.7);
  EXPECT_DOUBLE_EQ(a.skin_camouflage, 0.9);
  EXPECT_DOUBLE_EQ(a.shading, 0.2);
  EXPECT_FALSE(a.shirt.auto_colour);
  EXPECT_EQ(a.shirt.pattern, synth::Pattern::kChecks);
  EXPECT_DOUBLE_EQ(a.shirt.camouflage, 0.2);
  EXPECT_EQ(a.trousers.bgr, cv::Vec3b(0xc0, 0xc8, 0xc8));
  EXPECT_EQ(a.trousers.camouflage_toward, synth::Backdrop::kWall);
  EXPECT_TRUE(a.shoes.auto_colour);
  EXPECT_EQ(a.pattern_period_px, 6);
  EXPECT_DOUBLE_EQ(a.noise_sigma, 4);
  EXPECT_DOUBLE_EQ(a.drift_amplitude, 0.02);
  EXPECT_DOUBLE_EQ(a.drift_period_frames, 100);
  EXPECT_DOUBLE_EQ(a.drift_rate_per_s, -0.12);
  EXPECT_EQ(a.drift_shape, synth::DriftShape::kTriangle);
  EXPECT_DOUBLE_EQ(a.gain_min, 0.7);
  EXPECT_DOUBLE_EQ(a.gain_max, 1.2);
  EXPECT_DOUBLE_EQ(a.gradient, 0.1);
  EXPECT_DOUBLE_EQ(a.gradient_turn_deg_per_s, 30);
  EXPECT_DOUBLE_EQ(a.shadow.shape.strength, 0.8);
  EXPECT_DOUBLE_EQ(a.shadow.ratio, 0.55);
  EXPECT_DOUBLE_EQ(a.shadow.softness_px, 4);
  EXPECT_DOUBLE_EQ(a.shadow.behind, 1);
  EXPECT_DOUBLE_EQ(a.shadow.shape.reach_px, 60);
  EXPECT_DOUBLE_EQ(a.shadow.shape.depth_px, 16);
  EXPECT_DOUBLE_EQ(a.shadow.shape.light_side, -0.2);
  EXPECT_DOUBLE_EQ(a.shake_px, 1.5);
  // CSV: nested keys by their dotted path.
  auto csv = Parse("name,motion,rgb,video,codec,appearance.skin,appearance.camouflage,appearance.drift.rate_per_s,"
                   "appearance.shirt.colour,appearance.wall_objects\n"
                   "c1,wave,true,true,h264,light,0.8,0.05,#a0b0c0,2\n", "m.csv");
  ASSERT_TRUE(csv.ok()) << csv.status().message();
  const synth::SequenceOptions& c = (*csv)[0].options;
  EXPECT_EQ(c.codec, synth::VideoFormat::kH264);
  EXPECT_EQ(c.appearance.skin, synth::SkinTone::kLight);
  EXPECT_DOUBLE_EQ(c.appearance.camouflage, 0.8);
  EXPECT_DOUBLE_EQ(c.appearance.drift_rate_per_s, 0.05);
  EXPECT_EQ(c.appearance.shirt.bgr, cv::Vec3b(0xc0, 0xb0, 0xa0));
  EXPECT_EQ(c.appearance.wall_objects, 2);
}

TEST(SequenceSpec, AppearanceErrorsNameTheField) {
  const std::string head = R"({"name": "a", "motion": "wave", "rgb": true, "video": true, )";
  const std::pair<std::string, const char*> cases[] = {
      {R"({"name": "a", "motion": "wave", "appearance": {"skin": "tan"}})", "appearance: the colour frames' look needs \"rgb\": true"},
      {head + R"("appearance": {"skin": "green"}})", "appearance.skin: 'green' is not none, light"},
      {head + R"("appearance": {"colour": 1}})", "appearance.colour: unknown key"},
      {head + R"("appearance": {"skin": "tan", "camouflage": 1.5}})", "appearance.camouflage: 1.500000 is outside [0"},
      {head + R"("appearance": {"camouflage": 0.5}})", "appearance.camouflage: needs a dressed person"},
      {head + R"("appearance": {"shirt": {"colour": "red"}}})", "appearance.shirt: clothes need a dressed person"},
      {head + R"("appearance": {"skin": "tan", "shirt": {"colour": "mauve"}}})", "appearance.shirt.colour: 'mauve' is not auto, #rrggbb"},
      {head + R"("appearance": {"skin": "tan", "shirt": {"pattern": "tartan"}}})", "appearance.shirt.pattern: 'tartan'"},
      {head + R"("appearance": {"skin": "tan", "trousers": {"camouflage_toward": "sky"}}})", "appearance.trousers.camouflage_toward: 'sky'"},
      {head + R"("appearance": {"skin": "tan", "hair": 3}})", "appearance.hair: expected \"none\" or an object"},
      {head + R"("appearance": {"wall": "pink"}})", "appearance.wall: 'pink' is not muted, beige, grey or white"},
      {head + R"("appearance": {"floor": "carpet"}})", "appearance.floor: 'carpet'"},
      {head + R"("appearance": {"wall_objects": 20}})", "appearance.wall_objects: 20 is outside [0, 12]"},
      {head + R"("appearance": {"sleeves": "none"}})", "appearance.sleeves: 'none' is not short or long"},
      {head + R"("appearance": {"drift": {"rate_per_s": 2}}})", "appearance.drift.rate_per_s: 2.000000 is outside"},
      {head + R"("appearance": {"drift": {"shape": "saw"}}})", "appearance.drift.shape: 'saw' is not ramp or triangle"},
      {head + R"("appearance": {"drift": {"speed": 1}}})", "appearance.drift.speed: unknown key"},
      {head + R"("appearance": {"drift": {"shape": "triangle", "gain_min": 1, "gain_max": 1}}})", "appearance.drift.gain_max: a triangle"},
      {head + R"("appearance": {"shadow": {"ratio": 1.2}}})", "appearance.shadow.ratio: 1.200000 is outside"},
      {head + R"("appearance": {"shadow": {"blur": 1}}})", "appearance.shadow.blur: unknown key"},
      {head + R"("appearance": {"shake_px": 25}})", "appearance.shake_px: 25.000000 is outside [0"},
      {head + R"("appearance": {"sensor_noise": "high"}})", "appearance.sensor_noise: expected a number"},
      {head + R"("codec": "vp9"})", "codec: 'vp9' is not ffv1, mjpg or h264"},
      {R"({"name": "a", "motion": "wave", "rgb": true, "codec": "mjpg"})", "codec: needs \"video\": true"},
      {head + R"("mjpg_quality": 50})", "mjpg_quality: only for \"codec\": \"mjpg\""},
      {head + R"("codec": "mjpg", "mjpg_quality": 101})", "mjpg_quality: 101 is outside [0, 100]"},
      {head + R"("camera": {"yaw_deg": 200}})", "camera.yaw_deg: 200.000000 is outside"},
  };
  for (const auto& [text, expected] : cases) {
    auto r = Parse(text);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.status().message().find(expected), std::string::npos) << "message: " << r.status().message()
                                                                      << "\nexpected: " << expected;
  }
  auto csv = Parse("name,motion,rgb,appearance.camouflage,appearance.camouflage.x\nc1,wave,true,0.5,1\n", "m.csv");
  ASSERT_FALSE(csv.ok());
  EXPECT_NE(csv.status().message().find("'camouflage' is also a plain field"), std::string::npos) << csv.status().message();
}

}  // namespace
}  // namespace geomocap::pipeline
