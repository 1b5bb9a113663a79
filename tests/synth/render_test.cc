// Ground truth on constructed poses of the vitruvian rig: regions, tips, visibility, sides,
// symmetry, projections, and the sequence folder of docs/GROUND_TRUTH.md.
#include "geomocap/synth/render.h"

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomocap/synth/sequence.h"
#include "synth_test_util.h"

namespace geomocap::synth {
namespace {

using test::Angles;
using test::kFront;
using test::kSide;
using test::L;

const Angles kArmsDown = {{"left_shoulder", {0, 0, -78}}, {"right_shoulder", {0, 0, 78}}};

double DistanceToSet(const cv::Mat& set, const Eigen::Vector2d& p) {
  cv::Mat dist;
  cv::distanceTransform(set == 0, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const cv::Point q(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
  if (!cv::Rect(0, 0, set.cols, set.rows).contains(q)) return 1e9;
  return dist.at<float>(q);
}

TEST(Render, FrontViewOfTPoseIsLeftRightSymmetric) {
  for (Projection proj : {Projection::kOrthographic, Projection::kPinhole}) {
    CameraOptions cam;
    cam.projection = proj;
    const auto r = test::RenderOne(test::Posed({}), kFront, cam);
    cv::Mat flipped, diff;
    cv::flip(r.mask, flipped, 1);
    cv::bitwise_xor(r.mask, flipped, diff);
    const int area = cv::countNonZero(r.mask);
    ASSERT_GT(area, 1000);
    // Pixel-centre rounding can shift the outline by one pixel: allow the outline's length.
    EXPECT_LT(cv::countNonZero(diff), area / 25) << ProjectionName(proj);
    EXPECT_NEAR(r.truth.tips[L(Label::kLeftHand)].x() + r.truth.tips[L(Label::kRightHand)].x(), r.mask.cols, 1.0);
  }
}

TEST(Render, SubjectsLeftHandIsOnTheImageRightInTheFrontView) {
  const auto r = test::RenderOne(test::Posed(kArmsDown), kFront);
  EXPECT_GT(r.truth.tips[L(Label::kLeftHand)].x(), r.mask.cols / 2.0);
  EXPECT_LT(r.truth.tips[L(Label::kRightHand)].x(), r.mask.cols / 2.0);
  EXPECT_GT(r.truth.tips[L(Label::kLeftFoot)].x(), r.truth.tips[L(Label::kRightFoot)].x());
  // Head on top, feet at the bottom (y down).
  EXPECT_LT(r.truth.tips[L(Label::kHead)].y(), r.truth.tips[L(Label::kLeftHand)].y());
  EXPECT_GT(r.truth.tips[L(Label::kLeftFoot)].y(), r.truth.tips[L(Label::kLeftHand)].y());
}

TEST(Render, SideViewOfTPoseIsNarrowerThanTheFrontView) {
  const auto front = test::RenderOne(test::Posed({}), kFront);
  const auto side = test::RenderOne(test::Posed({}), kSide);
  const cv::Rect f = cv::boundingRect(front.mask), s = cv::boundingRect(side.mask);
  EXPECT_LT(s.width, f.width / 2);
  EXPECT_NEAR(s.height, f.height, 0.03 * f.height);  // same fill of the image height
}

TEST(Render, TipsLieOnTheMaskBorder) {
  for (const Angles& pose : {Angles{}, kArmsDown}) {
    for (const ViewOptions& view : {kFront, ViewOptions{"yaw30", 30, 10}}) {
      const auto r = test::RenderOne(test::Posed(pose), view);
      cv::Mat background = r.mask == 0;
      for (int k = 0; k < kNumLabels; ++k) {
        const Eigen::Vector2d& tip = r.truth.tips[static_cast<size_t>(k)];
        EXPECT_LE(DistanceToSet(r.mask, tip), 1.5) << LabelName(static_cast<Label>(k)) << " " << view.name;
        EXPECT_LE(DistanceToSet(background, tip), 1.5) << LabelName(static_cast<Label>(k)) << " " << view.name;
      }
    }
  }
}

TEST(Render, RegionsAreInsideTheMaskAndHoldTheirTips) {
  const auto r = test::RenderOne(test::Posed(kArmsDown), kFront);
  cv::Mat outside;
  cv::bitwise_and(r.regions, r.mask == 0, outside);
  EXPECT_EQ(cv::countNonZero(outside), 0);
  for (int k = 0; k < kNumLabels; ++k) {
    cv::Mat bit;
    cv::bitwise_and(r.regions, cv::Scalar(1 << k), bit);
    EXPECT_GT(cv::countNonZero(bit), 20) << LabelName(static_cast<Label>(k));
    EXPECT_LE(DistanceToSet(bit, r.truth.tips[static_cast<size_t>(k)]), 1.5) << LabelName(static_cast<Label>(k));
  }
  // The left hand's region is on the image right, wrist to fingertips: below the shoulder.
  cv::Mat left;
  cv::bitwise_and(r.regions, cv::Scalar(1 << 1), left);
  const cv::Rect box = cv::boundingRect(left);
  EXPECT_GT(box.x, r.mask.cols / 2);
  const Eigen::Vector2d wrist = r.truth.tips[L(Label::kLeftHand)];
  EXPECT_TRUE(box.contains(cv::Point(static_cast<int>(wrist.x()) - 1, static_cast<int>(wrist.y()) - 1)) ||
              box.contains(cv::Point(static_cast<int>(wrist.x()), static_cast<int>(wrist.y()) - 2)));
}

TEST(Render, TPoseVisibilityFrontAndSide) {
  const auto front = test::RenderOne(test::Posed({}), kFront);
  for (int k = 0; k < kNumLabels; ++k)
    EXPECT_TRUE(front.truth.visible[static_cast<size_t>(k)]) << LabelName(static_cast<Label>(k));
  // From the side the arms point at and away from the camera: the hands are foreshortened
  // onto the shoulder and do not stick out; the head does. The feet lie one over the other:
  // neither stands out of the rest of the body, which holds the other foot (the overlap rule
  // called both visible).
  const auto side = test::RenderOne(test::Posed({}), kSide);
  EXPECT_FALSE(side.truth.visible[L(Label::kLeftHand)]);
  EXPECT_FALSE(side.truth.visible[L(Label::kRightHand)]);
  EXPECT_TRUE(side.truth.visible[L(Label::kHead)]);
  for (Label l : {Label::kLeftFoot, Label::kRightFoot}) {
    EXPECT_TRUE(side.truth.visible_overlap[L(l)]) << LabelName(l);
    EXPECT_FALSE(side.truth.visible[L(l)]) << LabelName(l);
    EXPECT_LT(side.truth.clearance_px[L(l)], kDefaultVisibilityMargin * side.body_height_px) << LabelName(l);
  }
}

TEST(Render, HandAgainstTheHipIsNotVisibleARaisedHandIs) {
  // Left arm hanging straight down: the hand lies against the hip and thigh, off them by
  // less than 1 % of the height. Half its region near the tip is off the rest of the body,
  // so the overlap rule calls it visible; it does not protrude.
  const auto down = test::RenderOne(test::Posed({{"left_shoulder", {0, 0, -90}}}), kFront);
  const size_t left = L(Label::kLeftHand);
  EXPECT_TRUE(down.truth.visible_overlap[left]);
  EXPECT_FALSE(down.truth.visible[left]);
  EXPECT_LT(down.truth.clearance_px[left], 0.01 * down.body_height_px);
  // The same arm 20 degrees out from the body: the hand hangs clear of the thigh.
  const auto out = test::RenderOne(test::Posed({{"left_shoulder", {0, 0, -70}}}), kFront);
  EXPECT_TRUE(out.truth.visible_overlap[left]);
  EXPECT_TRUE(out.truth.visible[left]);
  EXPECT_GT(out.truth.clearance_px[left], 0.1 * out.body_height_px);
  // Raised 60 degrees above the horizontal: visible by both rules, far from the body.
  const auto up = test::RenderOne(test::Posed({{"left_shoulder", {0, 0, 60}}}), kFront);
  EXPECT_TRUE(up.truth.visible_overlap[left]);
  EXPECT_TRUE(up.truth.visible[left]);
  EXPECT_GT(up.truth.clearance_px[left], 0.2 * up.body_height_px);
  // The margin decides between them: the hanging hand is visible under a zero margin, and a
  // margin above the raised hand's clearance hides it.
  const auto loose = test::RenderOne(test::Posed({{"left_shoulder", {0, 0, -90}}}), kFront, {}, {}, 0.0);
  EXPECT_TRUE(loose.truth.visible[left]);
  const auto strict = test::RenderOne(test::Posed({{"left_shoulder", {0, 0, 60}}}), kFront, {}, {}, 0.45);
  EXPECT_FALSE(strict.truth.visible[left]);
}

TEST(Render, ZeroMarginIsTheOverlapRuleAndProtrusionImpliesOverlap) {
  const Angles poses[] = {{},
                          kArmsDown,
                          {{"left_shoulder", {0, 0, 60}}, {"right_shoulder", {90, 30, 70}}, {"right_elbow", {0, 140, 0}}},
                          {{"left_shoulder", {0, 0, 130}}},
                          {{"left_hip", {0, 0, -20}}, {"right_hip", {0, 0, 20}}}};
  for (const Angles& pose : poses) {
    for (const ViewOptions& view : {kFront, kSide}) {
      const auto zero = test::RenderOne(test::Posed(pose), view, {}, {}, 0.0);
      const auto standard = test::RenderOne(test::Posed(pose), view);
      for (int k = 0; k < kNumLabels; ++k) {
        const size_t ku = static_cast<size_t>(k);
        EXPECT_EQ(zero.truth.visible[ku], zero.truth.visible_overlap[ku]) << view.name << " " << LabelName(static_cast<Label>(k));
        EXPECT_EQ(standard.truth.visible_overlap[ku], zero.truth.visible_overlap[ku]);
        if (standard.truth.visible[ku]) {
          EXPECT_TRUE(standard.truth.visible_overlap[ku]);
        }
        EXPECT_GE(standard.truth.clearance_px[ku], 0.0);
      }
    }
  }
}

TEST(Render, DistanceToMaskMatchesBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-20, 80), uy(-20, 60);
  for (int trial = 0; trial < 40; ++trial) {
    cv::Mat mask = cv::Mat::zeros(40, 60, CV_8UC1);
    const int blobs = std::uniform_int_distribution<int>(0, 3)(rng);
    for (int b = 0; b < blobs; ++b) {
      cv::circle(mask, cv::Point(std::uniform_int_distribution<int>(0, 59)(rng), std::uniform_int_distribution<int>(0, 39)(rng)),
                 std::uniform_int_distribution<int>(0, 6)(rng), cv::Scalar(255), cv::FILLED);
    }
    for (int i = 0; i < 25; ++i) {
      const Eigen::Vector2d p(ux(rng), uy(rng));
      double expected = 500;
      for (int y = 0; y < mask.rows; ++y) {
        for (int x = 0; x < mask.cols; ++x) {
          if (mask.at<uint8_t>(y, x)) expected = std::min(expected, std::hypot(x - p.x(), y - p.y()));
        }
      }
      EXPECT_NEAR(DistanceToMask(mask, p, 500), expected, 1e-9) << p.transpose() << " trial " << trial;
    }
  }
  EXPECT_EQ(DistanceToMask(cv::Mat(), {1, 1}, 7), 7);
  EXPECT_EQ(DistanceToMask(cv::Mat::zeros(5, 5, CV_8UC1), {std::nan(""), 1}, 7), 7);
}

TEST(Render, RaisedHandIsVisibleHandInFrontOfTheChestIsNot) {
  // Left arm raised clear, 60 degrees above the horizontal; right upper arm down and turned
  // in, the forearm folded up across the chest.
  const Angles pose = {{"left_shoulder", {0, 0, 60}}, {"right_shoulder", {90, 30, 70}}, {"right_elbow", {0, 140, 0}}};
  const auto r = test::RenderOne(test::Posed(pose), kFront);
  EXPECT_TRUE(r.truth.visible[L(Label::kLeftHand)]);
  EXPECT_FALSE(r.truth.visible[L(Label::kRightHand)]);
  EXPECT_TRUE(r.truth.visible[L(Label::kHead)]);
  // The right hand is over the torso, near the midline.
  EXPECT_NEAR(r.truth.tips[L(Label::kRightHand)].x(), r.mask.cols / 2.0, 0.1 * r.mask.cols);
  // An arm across the head hides the head: the rule applies to every label.
  const auto over = test::RenderOne(test::Posed({{"left_shoulder", {0, 0, 130}}}), kFront);
  EXPECT_FALSE(over.truth.visible[L(Label::kHead)]);
  EXPECT_TRUE(over.truth.visible[L(Label::kLeftHand)]);
}

TEST(Render, OrthographicAndFarPinholeAgree) {
  CameraOptions ortho, far;
  ortho.projection = Projection::kOrthographic;
  far.projection = Projection::kPinhole;
  far.fov_y_deg = 0.5;  // about 400 m away for the same framing
  const auto pose = test::Posed(kArmsDown);
  const auto a = test::RenderOne(pose, ViewOptions{"v", 20, 5}, ortho);
  const auto b = test::RenderOne(pose, ViewOptions{"v", 20, 5}, far);
  cv::Mat diff;
  cv::bitwise_xor(a.mask, b.mask, diff);
  EXPECT_LT(cv::countNonZero(diff), cv::countNonZero(a.mask) / 50);
  for (int k = 0; k < kNumLabels; ++k)
    EXPECT_LT((a.truth.tips[static_cast<size_t>(k)] - b.truth.tips[static_cast<size_t>(k)]).norm(), 1.5);
  for (size_t j = 0; j < a.subject.joints.size(); ++j) {
    Eigen::Vector2d pa, pb;
    a.camera.Project(a.subject.joints[j], &pa);
    b.camera.Project(b.subject.joints[j], &pb);
    EXPECT_LT((pa - pb).norm(), 1.5) << j;
  }
}

TEST(Render, CapsuleUnderOrthographicIsExact) {
  // A horizontal capsule: every pixel centre within the radius of the segment is set, none
  // beyond it by more than a pixel.
  Primitive2D p{{40.3, 50.2}, {120.7, 70.9}, 12.5, 12.5, BodyPart::kChest, true};
  cv::Mat m = cv::Mat::zeros(120, 160, CV_8UC1);
  DrawPrimitive(p, 255, &m);
  int wrong = 0;
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) {
      const cv::Point2d q(x, y), d = p.b - p.a;
      const double t = std::clamp((q - p.a).dot(d) / d.dot(d), 0.0, 1.0);
      const double dist = cv::norm(q - (p.a + t * d));
      if (dist < 12.5 - 1.0 && !m.at<uint8_t>(y, x)) ++wrong;
      if (dist > 12.5 + 1.0 && m.at<uint8_t>(y, x)) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0);
}

TEST(Render, CameraComingCloserGrowsTheSubject) {
  CameraOptions cam;
  cam.distance_factor_start = 1.0;
  cam.distance_factor_end = 0.5;
  std::vector<std::vector<Primitive>> frames(2);
  SubjectContext ctx;
  SubjectFrame s;
  SubjectAt(test::Posed(kArmsDown), 0, &ctx, &s);
  BuildBody(s.roles, {}, &frames[0]);
  frames[1] = frames[0];
  const ViewRig rig = FrameView(cam, kFront, 1.75, frames);
  std::vector<Primitive2D> p;
  cv::Mat m0, m1;
  ProjectBody(frames[0], CameraAt(rig, 0, 2), &p);
  RasteriseMask(p, cam.image_size, 0, &m0);
  ProjectBody(frames[1], CameraAt(rig, 1, 2), &p);
  RasteriseMask(p, cam.image_size, 0, &m1);
  const double ratio = static_cast<double>(cv::boundingRect(m1).height) / cv::boundingRect(m0).height;
  EXPECT_GT(ratio, 1.8);
  // Still inside the image at the closest distance.
  EXPECT_EQ(cv::countNonZero(m1.row(0)) + cv::countNonZero(m1.row(m1.rows - 1)), 0);
}

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SequenceOptions SmallSequence() {
  SequenceOptions o;
  o.motion = "wave";
  o.views = ViewSet::kBoth;
  o.camera.image_size = {160, 120};
  o.max_frames = 4;
  o.seed = 7;
  return o;
}

TEST(Sequence, WritesTheDocumentedLayoutAndTruthFields) {
  const auto dir = geomocap::test::MakeTempDir("synth_layout");
  ASSERT_TRUE(RenderSequence(SmallSequence(), dir).ok());
  ASSERT_TRUE(std::filesystem::exists(dir / "sequence.json"));
  EXPECT_FALSE(cv::imread((dir / "preview.png").string()).empty());
  const rig::RigDefinition rig = test::Vitruvian();
  for (const char* view : {"front", "side"}) {
    for (int k = 0; k < 4; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "%05d.png", k);
      const cv::Mat m = cv::imread((dir / view / "masks" / (std::string("mask_") + name)).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat g = cv::imread((dir / view / "regions" / (std::string("regions_") + name)).string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(m.empty()) << view << k;
      ASSERT_FALSE(g.empty()) << view << k;
      EXPECT_EQ(m.type(), CV_8UC1);
      EXPECT_EQ(m.size(), cv::Size(160, 120));
      double lo, hi;
      cv::minMaxLoc(m, &lo, &hi);
      EXPECT_EQ(hi, 255);
      cv::minMaxLoc(g, &lo, &hi);
      EXPECT_LT(hi, 32);
    }
    EXPECT_FALSE(std::filesystem::exists(dir / view / "masks" / "mask_00004.png"));
    const auto t = nlohmann::json::parse(ReadAll(dir / view / "truth.json"));
    EXPECT_EQ(t["version"], 2);
    EXPECT_EQ(t["view"], view);
    EXPECT_EQ(t["visibility"]["rule"], "protrusion");
    EXPECT_DOUBLE_EQ(t["visibility"]["margin"].get<double>(), kDefaultVisibilityMargin);
    EXPECT_EQ(t["image_size"], nlohmann::json::array({160, 120}));
    EXPECT_DOUBLE_EQ(t["frame_rate_hz"].get<double>(), 30.0);
    EXPECT_EQ(t["labels"], nlohmann::json::array({"head", "left_hand", "right_hand", "left_foot", "right_foot"}));
    ASSERT_EQ(t["joint_names"].size(), rig.skeleton.joints.size());
    EXPECT_EQ(t["joint_names"][0], "hips");
    ASSERT_EQ(t["frames"].size(), 4u);
    for (size_t k = 0; k < 4; ++k) {
      const auto& f = t["frames"][k];
      EXPECT_EQ(f["frame"], k);
      EXPECT_GT(f["silhouette_area"].get<int>(), 100);
      for (const char* label : {"head", "left_hand", "right_hand", "left_foot", "right_foot"}) {
        ASSERT_EQ(f["tips"][label].size(), 2u) << label;
        ASSERT_TRUE(f["visible"][label].is_boolean()) << label;
        ASSERT_TRUE(f["visible_overlap"][label].is_boolean()) << label;
        ASSERT_TRUE(f["clearance_px"][label].is_number()) << label;
        // Protrusion-visible implies overlap-visible, and a clearance of at least the margin.
        if (f["visible"][label].get<bool>()) {
          EXPECT_TRUE(f["visible_overlap"][label].get<bool>()) << label;
          EXPECT_GE(f["clearance_px"][label].get<double>(),
                    kDefaultVisibilityMargin * f["body_height_px"].get<double>() - 0.01) << label;
        }
      }
      // The standing height in the image: the framing fills about 0.8 of 120 px at most.
      EXPECT_GT(f["body_height_px"].get<double>(), 40);
      EXPECT_LT(f["body_height_px"].get<double>(), 120);
      ASSERT_EQ(f["joints_2d"].size(), rig.skeleton.joints.size());
      ASSERT_EQ(f["joints_3d"].size(), rig.skeleton.joints.size());
      // Metres, Y up: the head top of a 1.75 m subject is about 1.75 m up, the hips near 0.93 m.
      EXPECT_NEAR(f["joints_3d"][0][1].get<double>(), 0.93, 0.08);
      const int head_top = rig.skeleton.FindJoint("head_top");
      EXPECT_NEAR(f["joints_3d"][static_cast<size_t>(head_top)][1].get<double>(), 1.75, 0.1);
      // The head tip is the head top joint's projection (the head faces the camera, upright).
      const auto& ht = f["joints_2d"][static_cast<size_t>(head_top)];
      if (std::string(view) == "front") {
        EXPECT_NEAR(f["tips"]["head"][0].get<double>(), ht[0].get<double>(), 1.0);
        EXPECT_NEAR(f["tips"]["head"][1].get<double>(), ht[1].get<double>(), 1.0);
      }
    }
  }
  const auto s = nlohmann::json::parse(ReadAll(dir / "sequence.json"));
  EXPECT_EQ(s["version"], 1);
  EXPECT_EQ(s["motion"], "wave");
  EXPECT_EQ(s["num_frames"], 4);
  EXPECT_EQ(s["seed"], 7);
  EXPECT_EQ(s["views"], nlohmann::json::array({"front", "side"}));
  std::filesystem::remove_all(dir);
}

TEST(Sequence, SameSeedSameOutput) {
  const auto a = geomocap::test::MakeTempDir("synth_det_a"), b = geomocap::test::MakeTempDir("synth_det_b");
  SequenceOptions o = SmallSequence();
  o.motion = "dodge";
  ASSERT_TRUE(RenderSequence(o, a).ok());
  ASSERT_TRUE(RenderSequence(o, b).ok());
  for (const char* f : {"front/truth.json", "side/truth.json", "front/masks/mask_00003.png",
                        "side/regions/regions_00002.png", "sequence.json"})
    EXPECT_EQ(ReadAll(a / f), ReadAll(b / f)) << f;
  // Another seed varies the motion.
  o.seed = 8;
  ASSERT_TRUE(RenderSequence(o, b).ok());
  EXPECT_NE(ReadAll(a / "front/truth.json"), ReadAll(b / "front/truth.json"));
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST(Sequence, StartFrameAndYawShiftTheMotionAndTheCameras) {
  const auto a = geomocap::test::MakeTempDir("synth_start_a");
  const auto b = geomocap::test::MakeTempDir("synth_start_b");
  SequenceOptions o = SmallSequence();
  ASSERT_TRUE(RenderSequence(o, a).ok());
  o.start_frame = 2;
  o.max_frames = 2;
  o.yaw_deg = 25;
  ASSERT_TRUE(RenderSequence(o, b).ok());
  const auto ta = nlohmann::json::parse(ReadAll(a / "front/truth.json"));
  const auto tb = nlohmann::json::parse(ReadAll(b / "front/truth.json"));
  ASSERT_EQ(tb["frames"].size(), 2u);
  // Frame 0 of the shifted render is frame 2 of the first, in the world.
  const auto& ja = ta["frames"][2]["joints_3d"];
  const auto& jb = tb["frames"][0]["joints_3d"];
  ASSERT_EQ(ja.size(), jb.size());
  for (size_t j = 0; j < ja.size(); ++j) {
    for (size_t c = 0; c < 3; ++c) EXPECT_NEAR(ja[j][c].get<double>(), jb[j][c].get<double>(), 1e-3) << j;
  }
  const auto sb = nlohmann::json::parse(ReadAll(b / "sequence.json"));
  EXPECT_EQ(sb["start_frame"], 2);
  EXPECT_DOUBLE_EQ(sb["cameras"][0]["yaw_deg"].get<double>(), 25);
  EXPECT_DOUBLE_EQ(sb["cameras"][1]["yaw_deg"].get<double>(), 115);
  EXPECT_DOUBLE_EQ(sb["visibility_margin"].get<double>(), kDefaultVisibilityMargin);
  // Past the motion's end (the whole motion asked for): an error naming the option.
  o.max_frames = 0;
  o.start_frame = 100000;
  const Status s = RenderSequence(o, geomocap::test::MakeTempDir("synth_start_c"));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("start_frame"), std::string::npos) << s.message();
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST(Sequence, ProgressCanCancel) {
  const auto dir = geomocap::test::MakeTempDir("synth_cancel");
  const Status s = RenderSequence(SmallSequence(), dir, [](int done, int) { return done < 2; });
  EXPECT_EQ(s.code(), StatusCode::kCancelled);
  EXPECT_FALSE(std::filesystem::exists(dir / "sequence.json"));
  std::filesystem::remove_all(dir);
}

TEST(Sequence, BadOptionsNameTheField) {
  SequenceOptions o = SmallSequence();
  o.motion = "moonwalk";
  Status s = RenderSequence(o, geomocap::test::MakeTempDir("synth_bad"));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("moonwalk"), std::string::npos);
  o = SmallSequence();
  o.bvh_path = "x.bvh";
  s = o.Validate();
  EXPECT_NE(s.message().find("bone_map_path"), std::string::npos);
  o = SmallSequence();
  o.camera.fill = 1.5;
  EXPECT_NE(o.Validate().message().find("camera.fill"), std::string::npos);
  o = SmallSequence();
  o.visibility_margin = 0.7;
  EXPECT_NE(o.Validate().message().find("visibility_margin"), std::string::npos);
  o = SmallSequence();
  o.yaw_deg = 181;
  EXPECT_NE(o.Validate().message().find("yaw_deg"), std::string::npos);
  o = SmallSequence();
  o.bvh_path = "/nonexistent/x.bvh";
  o.bone_map_path = geomocap::test::SourceDir() / "rigs/maps/cmu.json";
  s = RenderSequence(o, geomocap::test::MakeTempDir("synth_bad2"));
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
}

TEST(Sequence, RendersRealBvhClipsThroughTheirBoneMaps) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto mocap = geomocap::test::SharedDataDir() / "mocap";
  const std::pair<const char*, const char*> cases[] = {
      {"cmu/cmu_01_01.bvh", "cmu"}, {"cmu/cmu_131_01.bvh", "cmu_131"},
      {"bandai-namco/dataset-1_wave-both-hands_normal_001.bvh", "bandai_namco"},
      {"edge-cases/mixamo_test_freebvh.bvh", "mixamo"}, {"edge-cases/test_mocapbank.bvh", "biovision19"}};
  for (const auto& [file, map] : cases) {
    if (!std::filesystem::exists(mocap / file)) continue;
    SequenceOptions o;
    o.bvh_path = mocap / file;
    o.bone_map_path = geomocap::test::SourceDir() / "rigs" / "maps" / (std::string(map) + ".json");
    o.camera.image_size = {160, 120};
    o.max_frames = 3;
    const auto dir = geomocap::test::MakeTempDir("synth_bvh");
    const Status s = RenderSequence(o, dir);
    ASSERT_TRUE(s.ok()) << file << ": " << s.ToString();
    const auto t = nlohmann::json::parse(ReadAll(dir / "front" / "truth.json"));
    const auto& f = t["frames"][0];
    // Upright and facing the camera: head above the feet, the left hand on the image right
    // of the right hand's side of the body (the left foot right of the right foot).
    EXPECT_LT(f["tips"]["head"][1].get<double>(), f["tips"]["left_foot"][1].get<double>()) << file;
    EXPECT_GT(f["tips"]["left_foot"][0].get<double>(), f["tips"]["right_foot"][0].get<double>() - 2) << file;
    EXPECT_GT(f["silhouette_area"].get<int>(), 300) << file;
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace geomocap::synth

