// The Bayesian tracker (thesis Chapter 3) on plain numbers: the prior maps' truncations, the
// random-walk gate, the sequential order, detection with no initial pose, noise rejection,
// re-detection after occlusion, the step-6 options, bad input and the profile files.
#include "geomocap/label/bayes.h"

#include <cmath>
#include <limits>
#include <functional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_paths.h"
#include "upright_figure.h"

namespace geomocap::label {
namespace {

using testing::kHead, testing::kLeftHand, testing::kRightHand, testing::kLeftFoot, testing::kRightFoot, testing::Upright;

// The star man's five tips for that figure (the subject's left hand on the image's right).
struct Star {
  ImagePoint head{160, 22}, left_hand{240, 60}, right_hand{80, 60}, left_foot{200, 218}, right_foot{120, 218};
};

BayesObservation Observe(int frame, std::vector<Candidate> candidates, SilhouetteMeasures m = Upright()) {
  BayesObservation o;
  o.frame = frame;
  o.has_silhouette = true;
  o.measures = m;
  o.candidates = std::move(candidates);
  return o;
}

std::vector<Candidate> StarCandidates(const Star& s = {}, float intensity = 40) {
  return {Candidate{s.head, intensity, 0}, Candidate{s.left_hand, intensity, 1}, Candidate{s.right_hand, intensity, 2},
          Candidate{s.left_foot, intensity, 3}, Candidate{s.right_foot, intensity, 4}};
}

void ExpectLabel(const TrackedFrame& f, int k, ImagePoint p, LabelState state) {
  const TrackedLabel& l = f.labels[static_cast<size_t>(k)];
  EXPECT_EQ(l.state, state) << kExtremityNames[static_cast<size_t>(k)];
  EXPECT_FLOAT_EQ(l.position.x, p.x) << kExtremityNames[static_cast<size_t>(k)];
  EXPECT_FLOAT_EQ(l.position.y, p.y) << kExtremityNames[static_cast<size_t>(k)];
}

TrackerOptions Plain() {
  TrackerOptions o;
  o.joined_feet = false;
  o.swap_repair = false;
  return o;
}

TEST(PriorMaps, HeadSliceIsZeroOutsideTheConeAndAboveTheTop) {
  const TrackingProfile p = DefaultProfile();
  const PriorMaps maps = BuildPriorMaps(Upright(), p);
  ASSERT_TRUE(maps.valid);
  EXPECT_NEAR(maps.cog_up, 100, 1e-3);
  EXPECT_NEAR(maps.centre[kHead].x, 160, 1e-3);
  EXPECT_GT(maps.At(kHead, {160, 25}), 0.5);
  // Just inside and just outside the cone, 60 px above the CoG.
  const double half = 0.5 * p.classes[kHead].cone_deg * 3.14159265 / 180;
  const double r = 90;
  EXPECT_GT(maps.At(kHead, {static_cast<float>(160 + r * std::sin(half * 0.9)), static_cast<float>(120 - r * std::cos(half * 0.9))}), 0);
  EXPECT_EQ(maps.At(kHead, {static_cast<float>(160 + r * std::sin(half * 1.1)), static_cast<float>(120 - r * std::cos(half * 1.1))}), 0);
  // Above the head height limit (a hand raised over the head, thesis Fig. 3.9), and below the CoG.
  EXPECT_EQ(maps.At(kHead, {160, 20 - 0.04f * 200 - 2}), 0);
  EXPECT_EQ(maps.At(kHead, {160, 150}), 0);
  // The slice follows the torso: leaning 45 degrees (the axis's top towards the image's right,
  // y down), the head is sought up and right, and a point straight above the CoG is outside.
  SilhouetteMeasures tilted = Upright();
  tilted.torso_angle = static_cast<float>(3.14159265 / 2 + 3.14159265 / 4);
  const PriorMaps t = BuildPriorMaps(tilted, p);
  EXPECT_GT(t.centre[kHead].x, 200);
  EXPECT_EQ(t.At(kHead, {160, 50}), 0);
  EXPECT_GT(t.At(kHead, t.centre[kHead]), 0.99);
}

TEST(PriorMaps, FeetAreZeroBelowTheLowestPointAndAboveTheCog) {
  const PriorMaps maps = BuildPriorMaps(Upright(), DefaultProfile());
  const Star s;
  EXPECT_GT(maps.At(kLeftFoot, s.left_foot), 0.5);
  EXPECT_GT(maps.At(kRightFoot, s.right_foot), 0.5);
  // The left foot's map prefers the image's right.
  EXPECT_GT(maps.At(kLeftFoot, s.left_foot), maps.At(kLeftFoot, s.right_foot));
  EXPECT_EQ(maps.At(kLeftFoot, {200, 219 + 0.04f * 200 + 1}), 0);
  EXPECT_EQ(maps.At(kLeftFoot, {165, 110}), 0);
  // Hands: zero beyond the reach from the shoulder.
  EXPECT_GT(maps.At(kLeftHand, s.left_hand), 0.3);
  EXPECT_EQ(maps.At(kLeftHand, {320, 120}), 0);
  // A disabled class has a zero map.
  TrackingProfile wheelchair = DefaultProfile();
  wheelchair.classes[kLeftFoot].enabled = false;
  EXPECT_EQ(BuildPriorMaps(Upright(), wheelchair).At(kLeftFoot, s.left_foot), 0);
}

TEST(PriorMaps, DegenerateMeasuresGiveNoMap) {
  SilhouetteMeasures m = Upright();
  m.height = 0;
  EXPECT_FALSE(BuildPriorMaps(m, DefaultProfile()).valid);
  m = Upright();
  m.centre_of_gravity.x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(BuildPriorMaps(m, DefaultProfile()).valid);
  const PriorMaps maps = BuildPriorMaps(Upright(), DefaultProfile());
  EXPECT_EQ(maps.At(kHead, {std::numeric_limits<float>::quiet_NaN(), 20}), 0);
  EXPECT_EQ(maps.At(7, {160, 20}), 0);
}

TEST(RandomWalk, GatesByTheClassCovariance) {
  const ClassProfile hand = DefaultProfile().classes[kLeftHand];
  EXPECT_DOUBLE_EQ(RandomWalk(hand, 200, {100, 100}, {100, 100}), 1.0);
  const double sigma = hand.walk_sigma[0] * 200;
  EXPECT_NEAR(RandomWalk(hand, 200, {100, 100}, {static_cast<float>(100 + sigma), 100}), std::exp(-0.5), 1e-6);
  EXPECT_LT(RandomWalk(hand, 200, {100, 100}, {static_cast<float>(100 + 4 * sigma), 100}), 1e-3);
}

TEST(BayesTracker, FirstFrameDetectsAllFiveWithNoInitialPose) {
  BayesTracker t(Plain());
  ASSERT_TRUE(t.Validate().ok());
  TrackedFrame f;
  const Star s;
  t.Step(Observe(0, StarCandidates()), &f);
  ExpectLabel(f, kHead, s.head, LabelState::kDetected);
  ExpectLabel(f, kLeftHand, s.left_hand, LabelState::kDetected);
  ExpectLabel(f, kRightHand, s.right_hand, LabelState::kDetected);
  ExpectLabel(f, kLeftFoot, s.left_foot, LabelState::kDetected);
  ExpectLabel(f, kRightFoot, s.right_foot, LabelState::kDetected);
  EXPECT_EQ(f.noise, 0);
  // The next frame, moved by a few pixels, is tracked.
  Star moved = s;
  moved.left_hand = {244, 56};
  moved.right_foot = {118, 218};
  t.Step(Observe(1, StarCandidates(moved)), &f);
  ExpectLabel(f, kLeftHand, moved.left_hand, LabelState::kTracked);
  ExpectLabel(f, kRightFoot, moved.right_foot, LabelState::kTracked);
  ExpectLabel(f, kHead, s.head, LabelState::kTracked);
}

TEST(BayesTracker, AJumpBeyondTheGateIsNotTracked) {
  BayesTracker t(Plain());
  TrackedFrame f;
  t.Step(Observe(0, StarCandidates()), &f);
  // The left hand jumps 60 px (7 sigma of its walk): no tracking; detection takes it anew.
  Star jumped;
  jumped.left_hand = {236, 120};
  t.Step(Observe(1, StarCandidates(jumped)), &f);
  ExpectLabel(f, kLeftHand, jumped.left_hand, LabelState::kDetected);
  ExpectLabel(f, kHead, jumped.head, LabelState::kTracked);
}

TEST(BayesTracker, AHeadCandidateIsNeverTakenAsAHandWhenBothFit) {
  // One candidate where both the head's and the left hand's maps accept it, and no other
  // upper point: the head (first in the order) takes it.
  BayesTracker t(Plain());
  TrackedFrame f;
  const ImagePoint top{172, 30};
  const PriorMaps maps = BuildPriorMaps(Upright(), DefaultProfile());
  ASSERT_GT(maps.At(kHead, top), 0.1);
  ASSERT_GT(maps.At(kLeftHand, top), 0.1);
  const Star s;
  t.Step(Observe(0, {Candidate{top, 30, 0}, Candidate{s.left_foot, 30, 1}, Candidate{s.right_foot, 30, 2}}), &f);
  ExpectLabel(f, kHead, top, LabelState::kDetected);
  EXPECT_FALSE(f.present(kLeftHand));
  EXPECT_FALSE(f.present(kRightHand));
  // And in tracking mode too.
  t.Step(Observe(1, {Candidate{{173, 31}, 30, 0}, Candidate{s.left_foot, 30, 1}, Candidate{s.right_foot, 30, 2}}), &f);
  ExpectLabel(f, kHead, {173, 31}, LabelState::kTracked);
  EXPECT_FALSE(f.present(kLeftHand));
}

TEST(BayesTracker, LowIntensityNoiseIsRejectedAndOutsideEveryMapToo) {
  BayesTracker t(Plain());
  TrackedFrame f;
  std::vector<Candidate> c = StarCandidates();
  c.push_back(Candidate{{150, 150}, 1.0f, 5});   // a contour wiggle: intensity below m_a x h
  c.push_back(Candidate{{10, 230}, 80.0f, 6});   // far outside every map
  t.Step(Observe(0, c), &f);
  EXPECT_EQ(f.noise, 2);
  for (int k = 0; k < kNumClasses; ++k) EXPECT_LT(f.labels[static_cast<size_t>(k)].source, 5) << k;
  // The same low-intensity wiggle is rejected even where a hand map accepts it.
  BayesTracker u(Plain());
  const Star s;
  u.Step(Observe(0, {Candidate{s.head, 40, 0}, Candidate{s.left_hand, 1.0f, 1}}), &f);
  EXPECT_TRUE(f.present(kHead));
  EXPECT_FALSE(f.present(kLeftHand));
}

TEST(BayesTracker, AHandReappearingAfterOcclusionIsRedetected) {
  BayesTracker t(Plain());
  TrackedFrame f;
  const Star s;
  t.Step(Observe(0, StarCandidates()), &f);
  std::vector<Candidate> hidden = StarCandidates();
  hidden.erase(hidden.begin() + 1);  // the left hand goes behind the body
  for (int i = 1; i <= 4; ++i) {
    t.Step(Observe(i, hidden), &f);
    EXPECT_FALSE(f.present(kLeftHand)) << i;
    EXPECT_TRUE(f.present(kRightHand)) << i;
  }
  Star back;
  back.left_hand = {230, 130};  // reappears elsewhere
  t.Step(Observe(5, StarCandidates(back)), &f);
  ExpectLabel(f, kLeftHand, back.left_hand, LabelState::kDetected);
}

TEST(BayesTracker, HoldFillsShortGapsFlaggedInferredThenGivesUp) {
  TrackerOptions o = Plain();
  o.hold_frames = 2;
  BayesTracker t(o);
  TrackedFrame f;
  const Star s;
  t.Step(Observe(0, StarCandidates()), &f);
  std::vector<Candidate> hidden = StarCandidates();
  hidden.erase(hidden.begin() + 1);
  t.Step(Observe(1, hidden), &f);
  ExpectLabel(f, kLeftHand, s.left_hand, LabelState::kInferred);
  EXPECT_EQ(f.labels[kLeftHand].source, -1);
  t.Step(Observe(2, hidden), &f);
  EXPECT_EQ(f.labels[kLeftHand].state, LabelState::kInferred);
  t.Step(Observe(3, hidden), &f);
  EXPECT_FALSE(f.present(kLeftHand));
  std::string rows;
  t.Step(Observe(4, StarCandidates()), &f);
  AppendTrackRows(f, &rows);
  EXPECT_NE(rows.find("4,left_hand,240.00,60.00,40.000,detected\n"), std::string::npos) << rows;
}

TEST(BayesTracker, JoinedFeetLabelBothFeet) {
  TrackerOptions o = Plain();
  o.joined_feet = true;
  BayesTracker t(o);
  TrackedFrame f;
  const Star s;
  t.Step(Observe(0, {Candidate{s.head, 40, 0}, Candidate{{160, 218}, 50, 1}}), &f);
  ASSERT_TRUE(f.present(kLeftFoot));
  ASSERT_TRUE(f.present(kRightFoot));
  EXPECT_EQ(f.labels[kLeftFoot].source, f.labels[kRightFoot].source);
  BayesTracker plain(Plain());
  plain.Step(Observe(0, {Candidate{s.head, 40, 0}, Candidate{{160, 218}, 50, 1}}), &f);
  EXPECT_NE(f.present(kLeftFoot), f.present(kRightFoot));
}

TEST(BayesTracker, SwapRepairPutsAPairBackOnTheSidesTheMapsSay) {
  // The left foot passes in front of the right one (lifted, so the two never fuse) and the feet
  // stay crossed. Tracking follows each foot; the repair trusts the maps once they have
  // disagreed with the labels for swap_frames frames in a row (thesis Fig. 3.20: inversions
  // after same-class fusion "eventually get corrected").
  for (bool repair : {false, true}) {
    TrackerOptions o = Plain();
    o.swap_repair = repair;
    BayesTracker t(o);
    TrackedFrame f;
    t.Step(Observe(0, StarCandidates()), &f);
    int swapped_at = -1;
    for (int i = 1; i <= 14; ++i) {
      Star st;
      const float d = std::min(80.f, static_cast<float>(i) * 10.f);
      st.left_foot = {200 - d, 206};
      st.right_foot = {120 + d, 218};
      t.Step(Observe(i, StarCandidates(st)), &f);
      if (swapped_at < 0 && f.labels[kLeftFoot].position.x > 160 && i > 5) swapped_at = i;
    }
    if (repair) {
      EXPECT_GT(f.labels[kLeftFoot].position.x, 160) << "repaired: the left foot is on the image's right";
      EXPECT_GT(swapped_at, 5);
    } else {
      EXPECT_LT(f.labels[kLeftFoot].position.x, 160) << "unrepaired: tracking followed the crossing";
      EXPECT_EQ(f.labels[kLeftFoot].state, LabelState::kTracked);
    }
  }
}

TEST(BayesTracker, OneEuroSmoothsJitter) {
  TrackerOptions o = Plain();
  o.smoothing.enabled = true;
  BayesTracker smooth(o);
  BayesTracker raw(Plain());
  TrackedFrame fs, fr;
  double var_s = 0, var_r = 0;
  for (int i = 0; i < 60; ++i) {
    Star st;
    const float jitter = (i % 2 == 0) ? 2.f : -2.f;
    st.head = {160 + jitter, 22};
    smooth.Step(Observe(i, StarCandidates(st)), &fs);
    raw.Step(Observe(i, StarCandidates(st)), &fr);
    if (i >= 10) {
      var_s += std::pow(static_cast<double>(fs.labels[kHead].position.x) - 160, 2);
      var_r += std::pow(static_cast<double>(fr.labels[kHead].position.x) - 160, 2);
    }
  }
  EXPECT_LT(var_s, 0.25 * var_r);
}

TEST(BayesTracker, NoSilhouetteOrGarbageGivesADefinedFrame) {
  BayesTracker t(TrackerOptions{});
  TrackedFrame f;
  BayesObservation none;
  none.frame = 3;
  none.candidates = StarCandidates();
  t.Step(none, &f);
  EXPECT_EQ(f.frame, 3);
  for (int k = 0; k < kNumClasses; ++k) EXPECT_FALSE(f.present(k));
  EXPECT_EQ(f.noise, 5);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  t.Step(Observe(4, {Candidate{{nan, nan}, nan, 0}, Candidate{{1e30f, -1e30f}, 1e30f, 1}}), &f);
  for (int k = 0; k < kNumClasses; ++k) EXPECT_FALSE(f.present(k));
  t.Step(Observe(5, {}), &f);
  EXPECT_EQ(f.noise, 0);
}

TEST(BayesTracker, TrackingDoesNotFollowAHandOntoAFaintMaximum) {
  // The left hand is drawn against the body: its maximum fades to an elbow's (intensity 2 px of
  // a 200 px figure, 0.01 h) a few pixels on. Tracked by default only above 0.02 h; with the
  // floor off, the tracking step takes it as the thesis's does.
  for (const double floor : {0.02, 0.0}) {
    TrackerOptions o = Plain();
    o.track_min_intensity = floor;
    BayesTracker t(o);
    TrackedFrame f;
    t.Step(Observe(0, StarCandidates()), &f);
    std::vector<Candidate> faint = StarCandidates();
    faint[1] = Candidate{{236, 64}, 2, 1};
    t.Step(Observe(1, faint), &f);
    EXPECT_EQ(f.present(kLeftHand), floor == 0.0) << floor;
    EXPECT_TRUE(f.present(kRightHand));
  }
}

TEST(BayesTracker, ALostHeadTakesItsPointBackFromAHandThatWalkedOntoIt) {
  // The head's point vanishes (the body turning over) while the right hand rises to where the
  // head was and tracks on there; the head's point comes back under it and the hand's own
  // point reappears at the side. The thesis's order (tracking before detection) leaves the
  // hand on the head for good; detecting a head lost for 5 frames first gives it back.
  for (const int after : {5, 0}) {
    TrackerOptions o = Plain();
    o.head_first_after = after;
    BayesTracker t(o);
    TrackedFrame f;
    const Star star;
    t.Step(Observe(0, StarCandidates(star, 30)), &f);
    for (int i = 1; i <= 8; ++i) {
      const float a = static_cast<float>(i) / 8;
      const ImagePoint hand{star.right_hand.x + a * (160 - star.right_hand.x), star.right_hand.y + a * (24 - star.right_hand.y)};
      t.Step(Observe(i, {Candidate{star.left_hand, 30, 0}, Candidate{hand, 30, 1}, Candidate{star.left_foot, 30, 2},
                         Candidate{star.right_foot, 30, 3}}),
             &f);
    }
    for (int i = 9; i < 12; ++i) t.Step(Observe(i, StarCandidates(Star{{160, 24}}, 30)), &f);
    if (after > 0) {
      ExpectLabel(f, kHead, {160, 24}, LabelState::kTracked);
      ExpectLabel(f, kRightHand, star.right_hand, LabelState::kTracked);
    } else {
      EXPECT_FALSE(f.present(kHead));
      ExpectLabel(f, kRightHand, {160, 24}, LabelState::kTracked);
    }
  }
}

TEST(TrackerOptions, InvalidValuesAreRejectedWithTheField) {
  TrackerOptions o;
  o.profile.classes[kLeftHand].walk_sigma = {0, 1};
  BayesTracker t(o);
  const Status s = t.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("classes.left_hand.walk_sigma"), std::string::npos) << s.message();
  o = TrackerOptions{};
  o.hold_frames = -1;
  EXPECT_FALSE(BayesTracker(o).Validate().ok());
  o = TrackerOptions{};
  o.track_min_intensity = -0.1;
  EXPECT_FALSE(BayesTracker(o).Validate().ok());
  o = TrackerOptions{};
  o.head_first_after = -1;
  EXPECT_FALSE(BayesTracker(o).Validate().ok());
  o = TrackerOptions{};
  o.head_first_max_intensity = 0;
  EXPECT_FALSE(BayesTracker(o).Validate().ok());
  o = TrackerOptions{};
  o.profile.gate_soft = 2 * o.profile.gate_hard;
  EXPECT_FALSE(BayesTracker(o).Validate().ok());
}

TEST(Profiles, TheDefaultIsTheBipedStandingFile) {
  const auto path = test::SourceDir() / "rigs" / "profiles" / "biped_standing.json";
  auto p = LoadProfileJson(path);
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(nlohmann::json::parse(ProfileToJson(*p)), nlohmann::json::parse(ProfileToJson(DefaultProfile())));
  // Round trip.
  auto again = ParseProfileJson(ProfileToJson(*p), "again");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(ProfileToJson(*again), ProfileToJson(*p));
}

TEST(Profiles, WheelchairHasNoFeetAndTennisHasALongerRacketArm) {
  auto w = LoadProfileJson(test::SourceDir() / "rigs" / "profiles" / "wheelchair.json");
  ASSERT_TRUE(w.ok()) << w.status().message();
  EXPECT_FALSE(w->classes[kLeftFoot].enabled);
  EXPECT_FALSE(w->classes[kRightFoot].enabled);
  EXPECT_TRUE(w->classes[kLeftHand].enabled);
  auto t = LoadProfileJson(test::SourceDir() / "rigs" / "profiles" / "tennis.json");
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_DOUBLE_EQ(t->classes[kRightHand].reach, 2 * t->classes[kLeftHand].reach);
  EXPECT_GT(t->classes[kRightHand].walk_sigma[0], t->classes[kLeftHand].walk_sigma[0]);
  // The racket tip far out on the image's left is a right "hand" for tennis, not for biped.
  const ImagePoint racket{10, 60};
  EXPECT_GT(BuildPriorMaps(Upright(), *t).At(kRightHand, racket), 0);
  EXPECT_EQ(BuildPriorMaps(Upright(), DefaultProfile()).At(kRightHand, racket), 0);
}

TEST(Profiles, BadFilesNameTheField) {
  const std::string good = ProfileToJson(DefaultProfile());
  struct Case {
    const char* what;
    std::function<void(nlohmann::json&)> edit;
    const char* expected;
  };
  const Case cases[] = {
      {"missing field", [](nlohmann::json& j) { j["classes"]["head"].erase("prior"); }, "x.json: classes.head.prior: missing"},
      {"future version", [](nlohmann::json& j) { j["version"] = 2; }, "x.json: version: expected 1"},
      {"wrong type", [](nlohmann::json& j) { j["classes"]["left_hand"]["walk_sigma"] = "fast"; },
       "classes.left_hand.walk_sigma: expected two positive numbers"},
      {"negative sigma", [](nlohmann::json& j) { j["classes"]["left_foot"]["map_sigma"] = {0.1, -1}; },
       "classes.left_foot.map_sigma: expected two positive numbers"},
      {"unknown field", [](nlohmann::json& j) { j["gating"]["hardd"] = 1; }, "gating.hardd: unknown field"},
      {"prior out of range", [](nlohmann::json& j) { j["classes"]["head"]["prior"] = 3; }, "classes.head.prior: expected a number in (0, 1]"},
      {"bad order", [](nlohmann::json& j) { j["order"] = {"head", "head", "left_hand", "right_hand", "left_foot"}; }, "order:"},
      {"missing class", [](nlohmann::json& j) { j["classes"].erase("right_foot"); }, "classes.right_foot: missing"},
      {"soft above hard", [](nlohmann::json& j) { j["gating"]["soft"] = 0.9; }, "gating.soft"},
      {"no class", [](nlohmann::json& j) {
         for (auto& [k, v] : j["classes"].items()) v["enabled"] = false;
       }, "no class is enabled"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = nlohmann::json::parse(good);
    c.edit(j);
    auto p = ParseProfileJson(j.dump(), "x.json");
    ASSERT_FALSE(p.ok()) << c.what;
    EXPECT_NE(p.status().message().find(c.expected), std::string::npos) << c.what << ": " << p.status().message();
  }
  auto broken = ParseProfileJson("{\"name\": ", "broken.json");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("broken.json"), std::string::npos);
  auto missing = LoadProfileJson("/nonexistent/p.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/p.json"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::label
