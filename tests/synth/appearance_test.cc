#include "geomocap/synth/appearance.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <functional>

#include "geomocap/synth/contact_sheet.h"
#include "geomocap/synth/part_image.h"
#include "geomocap/synth/stick_figure.h"
#include "synth_test_util.h"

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

// FNV-1a over the image bytes, row by row.
uint64_t Hash(const cv::Mat& m) {
  uint64_t h = 1469598103934665603ULL;
  for (int y = 0; y < m.rows; ++y) {
    const uint8_t* p = m.ptr<uint8_t>(y);
    for (size_t i = 0; i < static_cast<size_t>(m.cols) * m.elemSize(); ++i) {
      h ^= p[i];
      h *= 1099511628211ULL;
    }
  }
  return h;
}

// The renderer of commit c394357 (before skin, camouflage, presets, shadows and shake), run with
// the default options on the star figure: these hashes are what it wrote on Debian 12 (OpenCV
// 4.6's cv::RNG). With every new option at its default the renders must not change by one byte,
// so old benchmark folders and tables stay valid.
TEST(Appearance, DefaultOptionsRenderByteForByteAsBefore) {
  const cv::Mat mask = FigureMask();
  cv::Mat parts(mask.size(), CV_8UC1, cv::Scalar(3));
  parts.rowRange(0, 100).setTo(4);
  parts.colRange(0, 150).setTo(7);
  struct Golden { uint64_t seed, background, frame0, frame7, parts3; };
  const Golden golden[] = {{5, 0x265accb0ba1cbf43ULL, 0xfe00b0881d0b623aULL, 0x25fd19bcc49da0b1ULL, 0xd01f94580e233972ULL},
                           {11, 0x43a7d41a841e4dfdULL, 0x75853d85556f22f1ULL, 0x838d19e33265f838ULL, 0xfc2b10ee106ec26cULL}};
  AppearanceOptions explicit_zero;  // the new options spelt out at their "off" values
  explicit_zero.camouflage = 0;
  explicit_zero.wall_objects = 0;
  explicit_zero.drift_rate_per_s = 0;
  explicit_zero.gradient = 0;
  explicit_zero.shake_px = 0;
  explicit_zero.shadow.shape.strength = 0;
  for (const AppearanceOptions& o : {AppearanceOptions{}, explicit_zero}) {
    for (const Golden& g : golden) {
      const AppearanceRenderer r = MakeRenderer(o, g.seed);
      cv::Mat f0, f7, fp, plate;
      ASSERT_TRUE(r.Render(mask, nullptr, 0, &f0).ok());
      ASSERT_TRUE(r.Render(mask, nullptr, 7, &f7).ok());
      ASSERT_TRUE(r.Render(mask, &parts, 3, &fp).ok());
      EXPECT_EQ(Hash(r.background()), g.background) << "seed " << g.seed;
      EXPECT_EQ(Hash(f0), g.frame0) << "seed " << g.seed;
      EXPECT_EQ(Hash(f7), g.frame7) << "seed " << g.seed;
      EXPECT_EQ(Hash(fp), g.parts3) << "seed " << g.seed;
      // The plate is the room lit as the frame: the old convertTo(gain) bytes.
      r.RenderPlate(7, &plate);
      cv::Mat expected;
      r.background().convertTo(expected, CV_8UC3, r.Gain(7));
      EXPECT_EQ(cv::norm(plate, expected, cv::NORM_INF), 0);
    }
  }
  // Camouflage dresses only a dressed person: the abstract figure is unchanged by it. The hashes
  // do see a change: one wall object is enough.
  AppearanceOptions camouflaged;
  camouflaged.camouflage = 0.5;
  cv::Mat f0;
  ASSERT_TRUE(MakeRenderer(camouflaged, 5).Render(mask, nullptr, 0, &f0).ok());
  EXPECT_EQ(Hash(f0), golden[0].frame0);
  AppearanceOptions one_object;
  one_object.wall_objects = 1;
  EXPECT_NE(Hash(MakeRenderer(one_object, 5).background()), golden[0].background);
}

// A dressed person on the vitruvian rig (arms raised clear of the body, legs apart), with its
// part image.
struct Dressed {
  test::Rendered r;
  cv::Mat parts, shade;
  AppearanceScene scene;
  cv::Point2d feet[2];
};
Dressed DressedSubject(cv::Size size = {320, 240}) {
  Dressed d;
  CameraOptions cam;
  cam.image_size = size;
  d.r = test::RenderOne(test::Posed({{"left_shoulder", {0, 0, 40}}, {"right_shoulder", {0, 0, -40}},
                                     {"left_hip", {0, 0, -12}}, {"right_hip", {0, 0, 12}}}),
                        test::kFront, cam);
  std::vector<Primitive> body;
  BuildBody(d.r.subject.roles, BodyOptions{}, &body);
  RasteriseParts(body, d.r.projected, d.r.camera, &d.parts, &d.shade);
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d& t = d.r.truth.tips[static_cast<size_t>(3 + k)];
    d.feet[k] = {t.x(), t.y()};
  }
  // The floor line under the lower toe, as RenderSequence finds it.
  Eigen::Vector3d toe = d.r.subject.roles[static_cast<size_t>(rig::BoneRole::kLeftToe)];
  toe.y() = 0;
  Eigen::Vector2d px;
  EXPECT_TRUE(d.r.camera.Project(toe, &px));
  d.scene.feet = d.feet;
  d.scene.floor_y = px.y();
  return d;
}

cv::Mat PartPixels(const cv::Mat& parts, std::initializer_list<BodyPart> which) {
  cv::Mat out = cv::Mat::zeros(parts.size(), CV_8UC1);
  for (BodyPart p : which) out.setTo(255, parts == static_cast<int>(p) + 1);
  return out;
}

AppearanceOptions DressedOptions() {
  AppearanceOptions o;
  o.skin = SkinTone::kMedium;
  o.noise_sigma = 0;
  o.drift_amplitude = 0;
  o.wall = WallPreset::kBeige;
  o.floor = FloorPreset::kLight;
  o.shading = 0;
  return o;
}

// CIE Lab (OpenCV's float scale, L in [0, 100]) of a BGR mean.
cv::Vec3f Lab(const cv::Scalar& bgr) {
  cv::Mat in(1, 1, CV_32FC3, cv::Scalar(bgr[0] / 255, bgr[1] / 255, bgr[2] / 255)), out;
  cv::cvtColor(in, out, cv::COLOR_BGR2Lab);
  return out.at<cv::Vec3f>(0, 0);
}
double DeltaE(const cv::Scalar& a, const cv::Scalar& b) { return cv::norm(Lab(a) - Lab(b)); }

TEST(Appearance, CamouflageOneTakesTheColourOfTheWallBehind) {
  const Dressed d = DressedSubject();
  const cv::Mat shirt = PartPixels(d.parts, {BodyPart::kChest, BodyPart::kAbdomen, BodyPart::kLeftUpperArm, BodyPart::kRightUpperArm});
  const cv::Mat skin = PartPixels(d.parts, {BodyPart::kLeftForearm, BodyPart::kRightForearm, BodyPart::kLeftHand, BodyPart::kRightHand});
  ASSERT_GT(cv::countNonZero(shirt), 500);
  ASSERT_GT(cv::countNonZero(skin), 100);
  AppearanceOptions o = DressedOptions();
  o.shirt.auto_colour = false;
  ASSERT_TRUE(ParseColour("red", &o.shirt.bgr));
  o.shirt.pattern = Pattern::kChecks;
  for (double camouflage : {0.0, 0.5, 1.0}) {
    o.camouflage = camouflage;
    const AppearanceRenderer r = MakeRenderer(o, 4);
    cv::Mat frame;
    ASSERT_TRUE(r.Render(d.r.mask, &d.parts, 0, &frame).ok());
    // The wall behind the shirt and the skin: the room's own pixels there.
    const double shirt_de = DeltaE(cv::mean(frame, shirt), cv::mean(r.background(), shirt));
    const double skin_de = DeltaE(cv::mean(frame, skin), cv::mean(r.background(), skin));
    if (camouflage == 1) {
      EXPECT_LT(shirt_de, 3) << "a red checked shirt at camouflage 1 is the wall's colour";
      EXPECT_LT(skin_de, 3);
    } else if (camouflage == 0) {
      EXPECT_GT(shirt_de, 40) << "red against beige";
      EXPECT_GT(skin_de, 5);
    } else {
      EXPECT_GT(shirt_de, 10);
      EXPECT_LT(shirt_de, 40);
    }
  }
  // Trousers are pulled toward the floor unless told otherwise.
  o.camouflage = 1;
  const AppearanceRenderer r = MakeRenderer(o, 4);
  const cv::Scalar floor = cv::Scalar(r.floor_mean()[0], r.floor_mean()[1], r.floor_mean()[2]);
  const cv::Scalar wall = cv::Scalar(r.wall_mean()[0], r.wall_mean()[1], r.wall_mean()[2]);
  const cv::Vec3b trousers = r.material(2)[0];
  EXPECT_LT(DeltaE(cv::Scalar(trousers[0], trousers[1], trousers[2]), floor), 1.5);
  o.trousers.camouflage_toward = Backdrop::kWall;
  const cv::Vec3b toward_wall = MakeRenderer(o, 4).material(2)[0];
  EXPECT_LT(DeltaE(cv::Scalar(toward_wall[0], toward_wall[1], toward_wall[2]), wall), 1.5);
  // A garment's own camouflage overrides the global one.
  o.shirt.camouflage = 0;
  const cv::Vec3b own = MakeRenderer(o, 4).material(1)[0];
  EXPECT_EQ(own, o.shirt.bgr);
}

TEST(Appearance, BareSkinOnHeadHandsAndForearmsClothesElsewhere) {
  const Dressed d = DressedSubject();
  AppearanceOptions o = DressedOptions();
  o.bald = true;
  const AppearanceRenderer r = MakeRenderer(o, 9);
  cv::Mat frame;
  ASSERT_TRUE(r.Render(d.r.mask, &d.parts, 0, &frame).ok());
  cv::Vec3b skin;
  ASSERT_TRUE(ParseColour("skin_medium", &skin));
  EXPECT_EQ(r.material(0)[0], skin);
  auto all_are = [&](const cv::Mat& where, const cv::Vec3b& c) {
    cv::Mat same;
    cv::inRange(frame, cv::Scalar(c[0], c[1], c[2]), cv::Scalar(c[0], c[1], c[2]), same);
    return cv::countNonZero(where) > 0 && cv::countNonZero(where & ~same) == 0;
  };
  for (BodyPart p : {BodyPart::kHead, BodyPart::kLeftHand, BodyPart::kRightHand, BodyPart::kLeftForearm, BodyPart::kRightForearm}) {
    EXPECT_TRUE(all_are(PartPixels(d.parts, {p}), skin)) << "part " << static_cast<int>(p);
  }
  const cv::Mat chest = PartPixels(d.parts, {BodyPart::kChest});
  cv::Mat skin_coloured;
  cv::inRange(frame, cv::Scalar(skin[0], skin[1], skin[2]), cv::Scalar(skin[0], skin[1], skin[2]), skin_coloured);
  EXPECT_EQ(cv::countNonZero(chest & skin_coloured), 0) << "the shirt is not skin";
  // Long sleeves cover the forearms; hair covers the top of the head.
  o.long_sleeves = true;
  o.bald = false;
  const AppearanceRenderer sleeved = MakeRenderer(o, 9);
  ASSERT_TRUE(sleeved.Render(d.r.mask, &d.parts, 0, &frame).ok());
  cv::inRange(frame, cv::Scalar(skin[0], skin[1], skin[2]), cv::Scalar(skin[0], skin[1], skin[2]), skin_coloured);
  EXPECT_EQ(cv::countNonZero(PartPixels(d.parts, {BodyPart::kLeftForearm}) & skin_coloured), 0);
  EXPECT_TRUE(all_are(PartPixels(d.parts, {BodyPart::kLeftHand}), skin));
  const int hair = cv::countNonZero(d.parts == kHairPartValue), face = cv::countNonZero(PartPixels(d.parts, {BodyPart::kHead}));
  EXPECT_GT(hair, face / 2) << "hair on the upper half of the head";
  EXPECT_GT(face, 0);
  // Shading darkens the limbs' sides: the shaded render is darker on the person, equal elsewhere.
  o.shading = 0.5;
  const AppearanceRenderer shaded = MakeRenderer(o, 9);
  cv::Mat flat, lit;
  AppearanceScene scene;
  scene.shade = &d.shade;
  ASSERT_TRUE(shaded.Render(d.r.mask, &d.parts, AppearanceScene{}, 0, &flat).ok());
  ASSERT_TRUE(shaded.Render(d.r.mask, &d.parts, scene, 0, &lit).ok());
  EXPECT_LT(cv::mean(lit, d.r.mask)[1], cv::mean(flat, d.r.mask)[1] - 5);
  EXPECT_EQ(cv::norm(lit, flat, cv::NORM_INF, ~d.r.mask), 0);
  // A dressed renderer without a part image is an error naming it.
  const Status missing = r.Render(d.r.mask, nullptr, 0, &frame);
  EXPECT_EQ(missing.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(missing.message().find("part image"), std::string::npos);
}

// The gain measured on the rendered frames (mean over the floor, which never clips) against
// the time: a least-squares line's slope, per second.
double MeasuredRatePerSecond(const AppearanceRenderer& r, int frames, double fps) {
  const cv::Mat empty = cv::Mat::zeros(r.background().size(), CV_8UC1);
  cv::Mat floor = cv::Mat::zeros(empty.size(), CV_8UC1);
  floor.rowRange(r.floor_row(), floor.rows).setTo(255);
  const double base = cv::mean(r.background(), floor)[1];
  double st = 0, sg = 0, stt = 0, stg = 0;
  cv::Mat frame;
  for (int k = 0; k < frames; ++k) {
    EXPECT_TRUE(r.Render(empty, nullptr, k, &frame).ok());
    const double t = k / fps, g = cv::mean(frame, floor)[1] / base;
    st += t;
    sg += g;
    stt += t * t;
    stg += t * g;
  }
  const double n = frames;
  return (n * stg - st * sg) / (n * stt - st * st);
}

TEST(Appearance, DriftRateMeasuredOnTheFramesMatchesTheOption) {
  AppearanceOptions o;
  o.noise_sigma = 0;
  o.drift_amplitude = 0;
  o.frame_rate_hz = 30;
  for (double rate : {0.05, -0.12, 0.15}) {
    o.drift_rate_per_s = rate;
    const AppearanceRenderer r = MakeRenderer(o, 2);
    // 60 frames = 2 s: within the default bounds [0.6, 1.4] for every rate here.
    EXPECT_NEAR(MeasuredRatePerSecond(r, 60, 30), rate, 0.004) << "rate " << rate;
    EXPECT_NEAR(r.Gain(60), 1 + 2 * rate, 1e-9);
  }
  // A ramp stops at its bound; a triangle turns there and comes back.
  o.drift_rate_per_s = 0.15;
  o.gain_max = 1.2;
  EXPECT_DOUBLE_EQ(MakeRenderer(o, 2).Gain(300), 1.2);
  o.drift_shape = DriftShape::kTriangle;
  o.gain_min = 0.8;
  const AppearanceRenderer tri = MakeRenderer(o, 2);
  double lo = 9, hi = 0;
  for (int k = 0; k < 300; ++k) {
    lo = std::min(lo, tri.Gain(k));
    hi = std::max(hi, tri.Gain(k));
  }
  EXPECT_NEAR(hi, 1.2, 0.01);
  EXPECT_NEAR(lo, 0.8, 0.01);
  EXPECT_NEAR(tri.Gain(40), 1.2, 1e-9) << "0.2 up at 0.15/s: the top at 1.33 s";
  EXPECT_NEAR(tri.Gain(60), 1.2 - 0.15 * (2 - 4.0 / 3), 1e-9);
  // A gradient makes the gain differ across the image, and turn.
  o.drift_rate_per_s = 0;
  o.gradient = 0.2;
  const AppearanceRenderer graded = MakeRenderer(o, 2);
  cv::Mat p0, p30;
  graded.RenderPlate(0, &p0);
  graded.RenderPlate(60, &p30);
  cv::Mat ratio;
  cv::divide(p0, graded.background(), ratio, 1, CV_32F);
  double rmin = 0, rmax = 0;
  cv::minMaxLoc(ratio.reshape(1), &rmin, &rmax);
  EXPECT_GT(rmax - rmin, 0.2);
  EXPECT_GT(cv::norm(p0, p30, cv::NORM_L1) / static_cast<double>(p0.total()), 1.0);
}

TEST(Appearance, CastShadowDarkensOnlyFloorPixelsOutsideTheMask) {
  const Dressed d = DressedSubject();
  AppearanceOptions o = DressedOptions();
  const AppearanceRenderer plain = MakeRenderer(o, 6);
  o.shadow.shape.strength = 1;
  o.shadow.ratio = 0.6;
  o.shadow.softness_px = 3;
  const AppearanceRenderer shadowed = MakeRenderer(o, 6);
  cv::Mat a, b;
  ASSERT_TRUE(plain.Render(d.r.mask, &d.parts, d.scene, 0, &a).ok());
  ASSERT_TRUE(shadowed.Render(d.r.mask, &d.parts, d.scene, 0, &b).ok());
  cv::Mat changed;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::cvtColor(diff, changed, cv::COLOR_BGR2GRAY);
  changed = changed > 0;
  ASSERT_GT(cv::countNonZero(changed), 200) << "a shadow was drawn";
  EXPECT_EQ(cv::countNonZero(changed & d.r.mask), 0) << "never on the person";
  EXPECT_EQ(cv::countNonZero(changed.rowRange(0, plain.floor_row())), 0) << "only on the floor";
  // Darker, by no more than the core ratio, the three channels alike (hue and texture kept).
  int cores = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      if (!changed.at<uint8_t>(y, x)) continue;
      const cv::Vec3b p = a.at<cv::Vec3b>(y, x), q = b.at<cv::Vec3b>(y, x);
      const double ratio = static_cast<double>(q[1]) / p[1];
      EXPECT_LE(q[1], p[1]);
      EXPECT_GE(ratio, 0.6 - 0.02);
      for (int k : {0, 2}) EXPECT_NEAR(q[k], p[k] * ratio, 1.5) << x << "," << y;
      cores += ratio < 0.62 ? 1 : 0;
    }
  }
  EXPECT_GT(cores, 50) << "the core reaches the ratio";
  // The shadow's pixels touch the feet: it lies under them.
  cv::Mat near_feet;
  cv::dilate(PartPixels(d.parts, {BodyPart::kLeftFoot, BodyPart::kRightFoot}), near_feet, cv::Mat(), {-1, -1}, 4);
  EXPECT_GT(cv::countNonZero(changed & near_feet), 10);
}

// The sub-pixel shift of `frame` against `plate` (grey levels), by phase correlation.
cv::Point2d PhaseShift(const cv::Mat& plate, const cv::Mat& frame) {
  cv::Mat a, b, fa, fb;
  cv::cvtColor(plate, a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(frame, b, cv::COLOR_BGR2GRAY);
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  cv::Mat window;
  cv::createHanningWindow(window, fa.size(), CV_64F);  // the image borders are no edges of the room
  return cv::phaseCorrelate(fa, fb, window);
}

// The shift of the plate that matches `frame` best (sum of squared differences inside a margin),
// searched around `start` at 0.1 then 0.01 px.
cv::Point2d RefineShift(const cv::Mat& plate, const cv::Mat& frame, cv::Point2d start) {
  const cv::Rect inner(8, 8, plate.cols - 16, plate.rows - 16);
  cv::Mat shifted;
  for (const double step : {0.1, 0.01}) {
    cv::Point2d best = start;
    double best_ssd = 1e300;
    for (int j = -5; j <= 5; ++j) {
      for (int i = -5; i <= 5; ++i) {
        const cv::Point2d c(start.x + i * step, start.y + j * step);
        cv::warpAffine(plate, shifted, cv::Matx23d(1, 0, c.x, 0, 1, c.y), plate.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
        const double ssd = cv::norm(shifted(inner), frame(inner), cv::NORM_L2SQR);
        if (ssd < best_ssd) {
          best_ssd = ssd;
          best = c;
        }
      }
    }
    start = best;
  }
  return start;
}

TEST(Appearance, ShakeShiftsTheRoomAgainstTheUnshiftedPlate) {
  AppearanceOptions o = DressedOptions();
  o.skin = SkinTone::kNone;  // the room alone: no part image needed
  o.shake_px = 1.5;
  o.wall_objects = 4;  // edges in every direction for the correlation
  const AppearanceRenderer r = MakeRenderer(o, 8);
  const cv::Mat empty = cv::Mat::zeros(r.background().size(), CV_8UC1);
  cv::Mat plate, frame;
  r.RenderPlate(0, &plate);
  EXPECT_EQ(cv::norm(plate, r.background(), cv::NORM_INF), 0) << "no drift: the plate is the room, unshifted";
  double largest = 0;
  cv::Point2d previous(0, 0);
  for (int k = 0; k < 8; ++k) {
    const cv::Point2d asked = r.ShakeOffset(k);
    EXPECT_LE(std::hypot(asked.x, asked.y), 1.5 + 1e-9);
    largest = std::max(largest, std::hypot(asked.x, asked.y));
    EXPECT_NE(asked, previous) << "a new offset every frame";
    previous = asked;
    ASSERT_TRUE(r.Render(empty, nullptr, k, &frame).ok());
    const cv::Point2d measured = PhaseShift(plate, frame);
    // Phase correlation's sub-pixel peak is biased near half a pixel in both axes: 0.3 px.
    EXPECT_NEAR(measured.x, asked.x, 0.3) << "frame " << k;
    EXPECT_NEAR(measured.y, asked.y, 0.3) << "frame " << k;
    // Refined by the plate shifted to best match the frame (least squares on a grid down to
    // 0.01 px around the correlation's answer): the offset asked for, to the 1/32 px that
    // OpenCV's bilinear warp resolves (half of it each way) and the grid.
    const cv::Point2d refined = RefineShift(plate, frame, measured);
    EXPECT_NEAR(refined.x, asked.x, 1.0 / 64 + 0.011) << "frame " << k;
    EXPECT_NEAR(refined.y, asked.y, 1.0 / 64 + 0.011) << "frame " << k;
  }
  EXPECT_GT(largest, 0.5);
  // Without shake the frame is the plate.
  o.shake_px = 0;
  ASSERT_TRUE(MakeRenderer(o, 8).Render(empty, nullptr, 3, &frame).ok());
  EXPECT_EQ(cv::norm(frame, plate, cv::NORM_INF), 0);
}

TEST(Appearance, PresetsAndWallObjectsChangeTheRoom) {
  AppearanceOptions o;
  const cv::Mat muted = MakeRenderer(o, 1).background().clone();
  o.wall = WallPreset::kGrey;
  o.floor = FloorPreset::kWood;
  const AppearanceRenderer grey = MakeRenderer(o, 1);
  const cv::Vec3d w = grey.wall_mean();
  EXPECT_LT(std::max({std::abs(w[0] - w[1]), std::abs(w[1] - w[2]), std::abs(w[0] - w[2])}), 4) << "a grey wall";
  const cv::Vec3d f = grey.floor_mean();
  EXPECT_GT(f[2], f[0] + 30) << "a brown (wood) floor: more red than blue";
  o.wall_objects = 5;
  const AppearanceRenderer decorated = MakeRenderer(o, 1);
  cv::Mat diff;
  cv::absdiff(decorated.background(), grey.background(), diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  const int changed = cv::countNonZero(diff > 20);
  EXPECT_GT(changed, 2000) << "pictures and furniture with strong local contrast";
  const cv::Mat touched = diff > 0;
  EXPECT_EQ(cv::countNonZero(touched.rowRange(decorated.floor_row(), diff.rows)), 0) << "on the wall only";
  EXPECT_EQ(decorated.wall_mean(), grey.wall_mean()) << "camouflage targets the bare wall";
  EXPECT_GT(cv::norm(muted, grey.background(), cv::NORM_L1), 0);
}

TEST(Appearance, NewOptionsRejectedNamingTheField) {
  const std::pair<std::function<void(AppearanceOptions*)>, const char*> cases[] = {
      {[](AppearanceOptions* o) { o->camouflage = 1.5; }, "camouflage"},
      {[](AppearanceOptions* o) { o->drift_rate_per_s = 2; }, "drift_rate_per_s"},
      {[](AppearanceOptions* o) { o->gain_min = 1.2; }, "gain_min"},
      {[](AppearanceOptions* o) { o->gradient = 0.9; }, "gradient"},
      {[](AppearanceOptions* o) { o->shake_px = 50; }, "shake_px"},
      {[](AppearanceOptions* o) { o->shadow.ratio = 1; }, "shadow.ratio"},
      {[](AppearanceOptions* o) { o->shadow.shape.reach_px = -1; }, "shadow.reach_px"},
      {[](AppearanceOptions* o) { o->wall_objects = 13; }, "wall_objects"},
      {[](AppearanceOptions* o) { o->shirt.camouflage = 2; }, "shirt.camouflage"},
  };
  for (const auto& [set, field] : cases) {
    AppearanceOptions o;
    set(&o);
    const auto r = AppearanceRenderer::Create({32, 24}, o, 1);
    ASSERT_FALSE(r.ok()) << field;
    EXPECT_NE(r.status().message().find(field), std::string::npos) << r.status().message();
  }
  Garment g;
  std::string why;
  EXPECT_TRUE(ParseGarment("grey:plain:wall:0.6", &g, &why)) << why;
  EXPECT_FALSE(g.auto_colour);
  EXPECT_EQ(g.pattern, Pattern::kPlain);
  EXPECT_EQ(g.camouflage_toward, Backdrop::kWall);
  EXPECT_DOUBLE_EQ(g.camouflage, 0.6);
  EXPECT_TRUE(ParseGarment("#102030", &g, &why));
  EXPECT_EQ(g.bgr, cv::Vec3b(0x30, 0x20, 0x10));
  EXPECT_FALSE(ParseGarment("mauve", &g, &why));
  EXPECT_NE(why.find("unknown colour 'mauve'"), std::string::npos) << why;
  EXPECT_FALSE(ParseGarment("red:tartan", &g, &why));
  EXPECT_NE(why.find("pattern 'tartan'"), std::string::npos) << why;
  EXPECT_FALSE(ParseGarment("red:plain:ceiling", &g, &why));
  EXPECT_FALSE(ParseGarment("red:plain:wall:x", &g, &why));
  EXPECT_FALSE(ParseGarment("#12345g", &g, &why));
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
