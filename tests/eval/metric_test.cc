// The error metric on hand-made frames with known counts, the class-level rule, the region
// tolerance against a brute-force reference, candidate scoring, and EvaluateTrack on a folder.
#include "geomocap/eval/metric.h"

#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "eval/truth_fixture.h"
#include "support/test_paths.h"

namespace geomocap::eval {
namespace {

namespace fs = std::filesystem;
using test::Centre;
using test::Place;

constexpr double kTol = 2.0;

// A view folder holding the scenario truth, removed at the end of the test.
class ScenarioView : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = geomocap::test::MakeTempDir("eval-metric");
    test::WriteView(dir_, test::ScenarioTruth());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(InsideRegion, MatchesBruteForceDiscDilation) {
  const RegionMask regions = test::StandardRegions();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> ux(-6.f, 46.f), uy(-6.f, 36.f);
  std::uniform_int_distribution<int> ulabel(0, kNumLabels - 1);
  for (double tol : {0.0, 1.0, 1.5, 2.0, 3.7}) {
    for (int i = 0; i < 400; ++i) {
      const ImagePoint p{ux(rng), uy(rng)};
      const int label = ulabel(rng);
      // Naive reference: every pixel of the image, Euclidean distance to the rounded point.
      const double cx = std::floor(static_cast<double>(p.x) + 0.5), cy = std::floor(static_cast<double>(p.y) + 0.5);
      bool expected = false;
      for (int y = 0; y < regions.height && !expected; ++y) {
        for (int x = 0; x < regions.width && !expected; ++x) {
          expected = (regions.at(x, y) & (1 << label)) != 0 && std::hypot(x - cx, y - cy) <= tol;
        }
      }
      EXPECT_EQ(InsideRegion(regions, label, p, tol), expected) << p.x << "," << p.y << " label " << label;
    }
  }
}

TEST(InsideRegion, ToleranceIsADiscInPixels) {
  const RegionMask regions = test::StandardRegions();
  // Head region: x 15..24, y 0..5. One pixel below it.
  EXPECT_FALSE(InsideRegion(regions, kHead, {20, 6}, 0.0));
  EXPECT_TRUE(InsideRegion(regions, kHead, {20, 6}, 1.0));
  EXPECT_TRUE(InsideRegion(regions, kHead, {20, 7.4f}, 2.0));  // rounds to y 7: 2 px away
  EXPECT_FALSE(InsideRegion(regions, kHead, {20, 7.6f}, 2.0));  // rounds to y 8: 3 px away
  // Diagonal from the corner (24, 5): (26, 7) is 2.83 px away, outside a 2 px disc.
  EXPECT_FALSE(InsideRegion(regions, kHead, {26, 7}, 2.0));
  EXPECT_TRUE(InsideRegion(regions, kHead, {26, 7}, 3.0));
  // Off the image but within tolerance of the edge.
  EXPECT_TRUE(InsideRegion(regions, kHead, {20, -2}, 2.0));
  EXPECT_FALSE(InsideRegion(regions, kHead, {20, -1000}, 2.0));
  EXPECT_FALSE(InsideRegion(regions, kLeftHand, {20, 3}, 2.0));  // the wrong bit
}

TEST(ScoreFrame, LabelLevelRules) {
  const RegionMask regions = test::StandardRegions();
  TruthFrame truth = test::StandardTruth(0);
  truth.visible[kLeftFoot] = false;
  truth.visible[kRightFoot] = false;
  TrackFrame track = test::EmptyTrackFrame(0);
  Place(&track, kHead, {20, 15});              // present, outside: label error
  Place(&track, kRightHand, Centre(kRightHand));  // present, inside: correct
  Place(&track, kRightFoot, Centre(kRightFoot));  // hidden yet placed inside: correct
  // left_hand absent but visible: missed; left_foot absent and hidden: correct.
  const FrameOutcome o = ScoreFrame(truth, regions, &track, kTol);
  EXPECT_EQ(o.label_level[kHead], Outcome::kLabelError);
  EXPECT_EQ(o.label_level[kLeftHand], Outcome::kMissedDetection);
  EXPECT_EQ(o.label_level[kRightHand], Outcome::kCorrect);
  EXPECT_EQ(o.label_level[kLeftFoot], Outcome::kCorrect);
  EXPECT_EQ(o.label_level[kRightFoot], Outcome::kCorrect);
  EXPECT_DOUBLE_EQ(o.distance_px[kHead], 12.0);     // (20, 15) to the tip (20, 3)
  EXPECT_DOUBLE_EQ(o.distance_px[kRightHand], 0.0);
  EXPECT_TRUE(std::isnan(o.distance_px[kLeftHand]));   // absent
  EXPECT_TRUE(std::isnan(o.distance_px[kRightFoot]));  // present but hidden: not a tip to reach
  // No track rows at all: every visible extremity is missed.
  const FrameOutcome none = ScoreFrame(truth, regions, nullptr, kTol);
  EXPECT_EQ(none.label_level[kHead], Outcome::kMissedDetection);
  EXPECT_EQ(none.label_level[kLeftFoot], Outcome::kCorrect);
}

TEST(ScoreFrame, SwapCountsAtLabelLevelButNotAtClassLevel) {
  const RegionMask regions = test::StandardRegions();
  const TruthFrame truth = test::StandardTruth(0);
  TrackFrame track = test::EmptyTrackFrame(0);
  Place(&track, kHead, Centre(kHead));
  Place(&track, kLeftHand, Centre(kRightHand));
  Place(&track, kRightHand, Centre(kLeftHand));
  Place(&track, kLeftFoot, Centre(kRightFoot));
  Place(&track, kRightFoot, Centre(kLeftFoot));
  const FrameOutcome o = ScoreFrame(truth, regions, &track, kTol);
  for (int k : {kLeftHand, kRightHand, kLeftFoot, kRightFoot}) {
    EXPECT_EQ(o.label_level[static_cast<size_t>(k)], Outcome::kLabelError) << kLabelNames[static_cast<size_t>(k)];
    EXPECT_EQ(o.class_level[static_cast<size_t>(k)], Outcome::kCorrect) << kLabelNames[static_cast<size_t>(k)];
  }
  EXPECT_EQ(o.class_level[kHead], Outcome::kCorrect);
}

TEST(ScoreFrame, ClassLevelStillCountsAHandThatNoLabelReaches) {
  const RegionMask regions = test::StandardRegions();
  const TruthFrame truth = test::StandardTruth(0);
  // Both hand labels on the left hand: the right hand (visible) has no hand label.
  TrackFrame twice = test::EmptyTrackFrame(0);
  Place(&twice, kLeftHand, Centre(kLeftHand));
  Place(&twice, kRightHand, {34, 10});
  FrameOutcome o = ScoreFrame(truth, regions, &twice, kTol);
  EXPECT_EQ(o.label_level[kRightHand], Outcome::kLabelError);
  EXPECT_EQ(o.class_level[kLeftHand], Outcome::kCorrect);
  EXPECT_EQ(o.class_level[kRightHand], Outcome::kMissedDetection);

  // A lone left_hand label on the right hand, both hands visible: one hand is not found.
  TrackFrame lone = test::EmptyTrackFrame(0);
  Place(&lone, kLeftHand, Centre(kRightHand));
  o = ScoreFrame(truth, regions, &lone, kTol);
  EXPECT_EQ(o.label_level[kLeftHand], Outcome::kLabelError);
  EXPECT_EQ(o.label_level[kRightHand], Outcome::kMissedDetection);
  EXPECT_EQ(o.class_level[kLeftHand], Outcome::kMissedDetection);
  EXPECT_EQ(o.class_level[kRightHand], Outcome::kCorrect);

  // A hand label on no hand at all stays a label error at class level; the head has no partner.
  TrackFrame off = test::EmptyTrackFrame(0);
  Place(&off, kLeftHand, Centre(kLeftFoot));
  Place(&off, kHead, Centre(kLeftHand));
  o = ScoreFrame(truth, regions, &off, kTol);
  EXPECT_EQ(o.class_level[kLeftHand], Outcome::kLabelError);
  EXPECT_EQ(o.class_level[kHead], Outcome::kLabelError);
  EXPECT_EQ(o.class_level[kLeftFoot], Outcome::kMissedDetection);  // a hand label is not a foot label
}

// The property the header promises: a class-level error is always a label-level error too.
TEST(ScoreFrame, ClassLevelErrorsAreASubsetOfLabelLevelErrors) {
  const RegionMask regions = test::StandardRegions();
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pick(0, 2 * kNumLabels);  // a region centre, or off everything
  std::bernoulli_distribution coin(0.5);
  int class_errors = 0, label_errors = 0;
  for (int i = 0; i < 2000; ++i) {
    TruthFrame truth = test::StandardTruth(0);
    TrackFrame track = test::EmptyTrackFrame(0);
    for (int k = 0; k < kNumLabels; ++k) {
      truth.visible[static_cast<size_t>(k)] = coin(rng);
      const int where = pick(rng);
      if (where < kNumLabels) Place(&track, k, Centre(where));
      else if (where == kNumLabels) Place(&track, k, {20, 15});
    }
    const FrameOutcome o = ScoreFrame(truth, regions, &track, kTol);
    for (size_t k = 0; k < kNumLabels; ++k) {
      if (o.class_level[k] != Outcome::kCorrect) {
        ++class_errors;
        EXPECT_NE(o.label_level[k], Outcome::kCorrect) << "label " << kLabelNames[k] << " case " << i;
      }
      if (o.label_level[k] != Outcome::kCorrect) ++label_errors;
    }
  }
  EXPECT_GT(class_errors, 0);
  EXPECT_LT(class_errors, label_errors);  // swaps happen by chance and are forgiven
}

// The scenario of truth_fixture.h, tallied by hand:
//            frame 1        frame 2   frame 3   LE MD  rate   class
//   head     LE (10 px off)  -         hidden    1  0   25 %   25 %
//   l_hand   MD              LE (swap) MD        1  2   75 %   50 %  (swap forgiven)
//   r_hand   -               LE (swap) MD        1  1   50 %   25 %
//   l_foot   -               -         MD        0  1   25 %   25 %
//   r_foot   hidden, absent  -         MD        0  1   25 %   25 %
// average 40 %, class level 30 %.
void ExpectScenarioCounts(const EvalReport& r) {
  EXPECT_EQ(r.frames, 4);
  EXPECT_EQ(r.track_frames, 3);
  const int le[] = {1, 1, 1, 0, 0}, md[] = {0, 2, 1, 1, 1};
  const double rate[] = {25, 75, 50, 25, 25}, cls[] = {25, 50, 25, 25, 25};
  for (size_t k = 0; k < kNumLabels; ++k) {
    const LabelScore& s = r.labels[k];
    EXPECT_EQ(s.frames, 4) << kLabelNames[k];
    EXPECT_EQ(s.label_errors, le[k]) << kLabelNames[k];
    EXPECT_EQ(s.missed_detections, md[k]) << kLabelNames[k];
    EXPECT_DOUBLE_EQ(s.error_rate_percent, rate[k]) << kLabelNames[k];
    EXPECT_DOUBLE_EQ(s.class_error_rate_percent, cls[k]) << kLabelNames[k];
  }
  EXPECT_EQ(r.labels[kHead].visible_frames, 3);
  EXPECT_EQ(r.labels[kRightFoot].visible_frames, 3);
  EXPECT_EQ(r.labels[kLeftHand].visible_frames, 4);
  EXPECT_EQ(r.label_errors, 3);
  EXPECT_EQ(r.missed_detections, 5);
  EXPECT_DOUBLE_EQ(r.average_error_rate_percent, 40.0);
  EXPECT_DOUBLE_EQ(r.average_class_error_rate_percent, 30.0);
  // Distances: head {0, 12, 0} (hidden in frame 3), left_hand {0, 30 (swapped)}, right_hand
  // {0, 0, 30}, left_foot {0, 0, 0}, right_foot {0, 0} (hidden in frame 1). Pooled: thirteen
  // samples, ten of them 0.
  EXPECT_DOUBLE_EQ(r.labels[kHead].median_distance_px, 0.0);
  EXPECT_EQ(r.labels[kHead].distance_samples, 3);
  EXPECT_EQ(r.labels[kLeftHand].distance_samples, 2);
  EXPECT_DOUBLE_EQ(r.labels[kLeftHand].median_distance_px, 15.0);
  EXPECT_DOUBLE_EQ(r.labels[kRightHand].median_distance_px, 0.0);
  EXPECT_EQ(r.labels[kRightHand].distance_samples, 3);
  EXPECT_EQ(r.labels[kRightFoot].distance_samples, 2);
  EXPECT_DOUBLE_EQ(r.median_distance_px, 0.0);
}

TEST(TrackScorer, ScenarioInMemory) {
  auto track = ParseTrackCsv(test::ScenarioTrackCsv(), "track.csv");
  ASSERT_TRUE(track.ok()) << track.status().message();
  const RegionMask regions = test::StandardRegions();
  TrackScorer scorer{EvalOptions{}};
  size_t next = 0;
  for (const TruthFrame& t : test::ScenarioTruth()) {
    const TrackFrame* rows = next < track->frames.size() && track->frames[next].frame == t.frame
                                 ? &track->frames[next++]
                                 : nullptr;
    scorer.Add(t, regions, rows);
  }
  ExpectScenarioCounts(scorer.Finish());
}

TEST_F(ScenarioView, EvaluateTrackReadsTheFolder) {
  auto track = ParseTrackCsv(test::ScenarioTrackCsv(), "track.csv");
  ASSERT_TRUE(track.ok());
  auto report = EvaluateTrack(dir_, *track, EvalOptions{});
  ASSERT_TRUE(report.ok()) << report.status().message();
  EXPECT_EQ(report->view, "front");
  EXPECT_DOUBLE_EQ(report->tolerance_px, 2.0);
  ExpectScenarioCounts(*report);
}

TEST_F(ScenarioView, ToleranceDecidesANearMiss) {
  // Only frame 0, head 1 px below its region (y 6): inside with the default 2 px, an error at 0.
  std::string csv = "frame,label,x,y\n0,head,20,6\n0,left_hand,35,11\n0,right_hand,5,11\n"
                    "0,left_foot,27,27\n0,right_foot,13,27\n";
  auto track = ParseTrackCsv(csv, "near.csv");
  ASSERT_TRUE(track.ok());
  EvalOptions strict;
  strict.tolerance_px = 0;
  auto loose = EvaluateTrack(dir_, *track, EvalOptions{});
  auto exact = EvaluateTrack(dir_, *track, strict);
  ASSERT_TRUE(loose.ok() && exact.ok());
  EXPECT_EQ(loose->labels[kHead].label_errors, 0);
  EXPECT_EQ(exact->labels[kHead].label_errors, 1);
  EXPECT_DOUBLE_EQ(exact->tolerance_px, 0.0);
}

TEST_F(ScenarioView, TrackFrameNotInTheTruthIsAnError) {
  auto track = ParseTrackCsv(test::ScenarioTrackCsv() + "9,head,1,1,0\n", "track.csv");
  ASSERT_TRUE(track.ok());
  auto report = EvaluateTrack(dir_, *track, EvalOptions{});
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().code(), StatusCode::kDataError);
  EXPECT_NE(report.status().message().find("track.csv: track frame 9 is not in the ground truth (frames 0-3, 4 "
                                            "frames in '" + (dir_ / "truth.json").string() + "')"),
            std::string::npos)
      << report.status().message();
}

TEST_F(ScenarioView, HandBuiltTrackMustBeSorted) {
  Track track;
  track.source = "mem";
  track.frames = {test::EmptyTrackFrame(2), test::EmptyTrackFrame(1)};
  auto report = EvaluateTrack(dir_, track, EvalOptions{});
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(report.status().message().find("mem: track frames must be strictly increasing (frame 1 follows 2)"),
            std::string::npos)
      << report.status().message();
}

TEST_F(ScenarioView, MissingRegionMaskAndBadOptionsAreErrors) {
  auto track = ParseTrackCsv(test::ScenarioTrackCsv(), "track.csv");
  ASSERT_TRUE(track.ok());
  EvalOptions bad;
  bad.tolerance_px = -1;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("tolerance_px"), std::string::npos);
  EXPECT_EQ(EvaluateTrack(dir_, *track, bad).status().code(), StatusCode::kInvalidArgument);
  bad.tolerance_px = std::nan("");
  EXPECT_FALSE(bad.IsValid(nullptr));

  fs::remove(RegionMaskPath(dir_, 2));
  auto report = EvaluateTrack(dir_, *track, EvalOptions{});
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.status().message().find("regions_00002.png"), std::string::npos) << report.status().message();

  auto no_truth = EvaluateTrack(dir_ / "nope", *track, EvalOptions{});
  ASSERT_FALSE(no_truth.ok());
  EXPECT_EQ(no_truth.status().code(), StatusCode::kNotFound);
  EXPECT_NE(no_truth.status().message().find("truth.json"), std::string::npos);
}

// Hand-made dump on the standard regions, every extremity visible in three frames:
//   frame 0: head, left_hand, right_hand centres + one candidate on the belly (no region)
//   frame 1: head, both feet + one 1 px beside the left hand (inside with the 2 px tolerance)
//   frame 2: no rows
std::vector<FrameCandidates> HandMadeDump() {
  FrameCandidates f0;
  f0.frame = 0;
  f0.candidates = {{Centre(kHead), 50, 0}, {Centre(kLeftHand), 30, 10}, {Centre(kRightHand), 30, 20}, {{20, 15}, 2, 30}};
  FrameCandidates f1;
  f1.frame = 1;
  f1.candidates = {{Centre(kHead), 50, 0}, {Centre(kLeftFoot), 40, 10}, {Centre(kRightFoot), 40, 20}, {{31, 11}, 5, 30}};
  return {f0, f1};
}

void ExpectHandMadeDumpCounts(const CandidateReport& r) {
  EXPECT_EQ(r.frames, 3);
  const int detected[] = {2, 2, 1, 1, 1};
  for (size_t k = 0; k < kNumLabels; ++k) {
    EXPECT_EQ(r.labels[k].visible_frames, 3) << kLabelNames[k];
    EXPECT_EQ(r.labels[k].detected, detected[k]) << kLabelNames[k];
    EXPECT_DOUBLE_EQ(r.labels[k].detected_percent, 100.0 * detected[k] / 3) << kLabelNames[k];
  }
  EXPECT_EQ(r.visible_total, 15);
  EXPECT_EQ(r.detected_total, 7);
  EXPECT_DOUBLE_EQ(r.detected_percent, 100.0 * 7 / 15);
  EXPECT_EQ(r.candidates, 8);
  EXPECT_EQ(r.candidates_outside, 1);
  EXPECT_DOUBLE_EQ(r.outside_percent, 12.5);
  EXPECT_DOUBLE_EQ(r.mean_candidates_per_frame, 8.0 / 3);
}

TEST(CandidateScorer, HandMadeDump) {
  const auto dump = HandMadeDump();
  const RegionMask regions = test::StandardRegions();
  CandidateScorer scorer{EvalOptions{}};
  scorer.Add(test::StandardTruth(0), regions, &dump[0]);
  scorer.Add(test::StandardTruth(1), regions, &dump[1]);
  scorer.Add(test::StandardTruth(2), regions, nullptr);
  ExpectHandMadeDumpCounts(scorer.Finish());
}

TEST(CandidateScorer, HiddenExtremitiesAreNotCountedAndEmptyIsNaN) {
  TruthFrame hidden = test::StandardTruth(0);
  hidden.visible.fill(false);
  CandidateScorer scorer{EvalOptions{}};
  scorer.Add(hidden, test::StandardRegions(), nullptr);
  const CandidateReport r = scorer.Finish();
  EXPECT_EQ(r.visible_total, 0);
  EXPECT_TRUE(std::isnan(r.detected_percent));
  EXPECT_TRUE(std::isnan(r.labels[kHead].detected_percent));
  EXPECT_TRUE(std::isnan(r.outside_percent));
  EXPECT_DOUBLE_EQ(r.mean_candidates_per_frame, 0.0);
}

TEST(EvaluateCandidates, ReadsTheFolderAndRejectsUnknownFrames) {
  const fs::path dir = geomocap::test::MakeTempDir("eval-cand");
  test::WriteView(dir, {test::StandardTruth(0), test::StandardTruth(1), test::StandardTruth(2)});
  auto report = EvaluateCandidates(dir, HandMadeDump(), EvalOptions{});
  ASSERT_TRUE(report.ok()) << report.status().message();
  ExpectHandMadeDumpCounts(*report);
  EXPECT_EQ(report->view, "front");

  auto dump = HandMadeDump();
  dump[1].frame = 7;
  auto bad = EvaluateCandidates(dir, dump, EvalOptions{}, "c.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("c.csv: candidate frame 7 is not in the ground truth"), std::string::npos)
      << bad.status().message();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::eval

namespace geomocap::eval {
namespace {

TEST(PairOrientation, OwnSidesExchangedOrUndetermined) {
  const RegionMask regions = test::StandardRegions();
  const auto orient = [&](std::initializer_list<std::pair<int, ImagePoint>> labels) {
    TrackFrame f = test::EmptyTrackFrame(0);
    for (const auto& [k, p] : labels) Place(&f, k, p);
    return PairOrientation(regions, &f, kLeftHand, kRightHand, kTol);
  };
  EXPECT_EQ(orient({{kLeftHand, Centre(kLeftHand)}, {kRightHand, Centre(kRightHand)}}), 1);
  EXPECT_EQ(orient({{kLeftHand, Centre(kRightHand)}, {kRightHand, Centre(kLeftHand)}}), -1);
  EXPECT_EQ(orient({{kRightHand, Centre(kLeftHand)}}), -1);          // one label tells
  EXPECT_EQ(orient({{kLeftHand, Centre(kLeftHand)}, {kRightHand, {20, 15}}}), 1);  // the other is nowhere
  EXPECT_EQ(orient({{kLeftHand, Centre(kLeftHand)}, {kRightHand, Centre(kLeftHand)}}), 0);  // contradicting
  EXPECT_EQ(orient({{kLeftHand, {20, 15}}}), 0);
  EXPECT_EQ(orient({}), 0);
  EXPECT_EQ(PairOrientation(regions, nullptr, kLeftHand, kRightHand, kTol), 0);
}

TEST(TrackScorer, SwapEventsAcrossUndeterminedFrames) {
  const RegionMask regions = test::StandardRegions();
  // Hands: +, -, (absent), -, +, (both on the left hand): events at frames 1 and 4.
  // Feet: +, (absent), (absent), - (the left label alone, on the right foot), +, +: events at 3 and 4.
  std::vector<TrackFrame> frames(6);
  for (int f = 0; f < 6; ++f) frames[static_cast<size_t>(f)] = test::EmptyTrackFrame(f);
  const auto put = [&](int f, int k, int on) { Place(&frames[static_cast<size_t>(f)], k, Centre(on)); };
  put(0, kLeftHand, kLeftHand), put(0, kRightHand, kRightHand), put(0, kLeftFoot, kLeftFoot), put(0, kRightFoot, kRightFoot);
  put(1, kLeftHand, kRightHand), put(1, kRightHand, kLeftHand);
  put(3, kLeftHand, kRightHand), put(3, kLeftFoot, kRightFoot);
  put(4, kLeftHand, kLeftHand), put(4, kRightFoot, kRightFoot);
  put(5, kLeftHand, kLeftHand), put(5, kRightHand, kLeftHand), put(5, kLeftFoot, kLeftFoot);
  TrackScorer scorer{EvalOptions{}};
  for (int f = 0; f < 6; ++f) scorer.Add(test::StandardTruth(f), regions, f == 2 ? nullptr : &frames[static_cast<size_t>(f)]);
  const EvalReport r = scorer.Finish();
  EXPECT_EQ(r.swaps.hands, 2);
  EXPECT_EQ(r.swaps.feet, 2);
  EXPECT_DOUBLE_EQ(r.swaps.per_100_frames, 100.0 * 4 / 6);
  // A pair the options leave out is not counted.
  EvalOptions no_feet;
  no_feet.scored[kLeftFoot] = false;
  TrackScorer partial{no_feet};
  for (int f = 0; f < 6; ++f) partial.Add(test::StandardTruth(f), regions, f == 2 ? nullptr : &frames[static_cast<size_t>(f)]);
  const EvalReport p = partial.Finish();
  EXPECT_FALSE(p.swaps.feet_scored);
  EXPECT_EQ(p.swaps.feet, 0);
  EXPECT_DOUBLE_EQ(p.swaps.per_100_frames, 100.0 * 2 / 6);
}

}  // namespace
}  // namespace geomocap::eval
