// The oracle labeller on hand-made frames with exact expected errors (a candidate two labels
// want, a label without a candidate in its region, hidden and unscored labels), its assignment
// against brute force, the whole-sequence function's error paths, and the oracle and loss
// columns of EvaluateTrackWithOracle on the scenario folder.
#include "geomocap/eval/oracle.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "eval/truth_fixture.h"
#include "geomocap/eval/metric.h"
#include "support/test_paths.h"

namespace geomocap::eval {
namespace {

namespace fs = std::filesystem;
using test::Centre;

FrameCandidates Candidates(int frame, std::vector<ImagePoint> points) {
  FrameCandidates f;
  f.frame = frame;
  int index = 0;
  for (const ImagePoint& p : points) f.candidates.push_back({p, 10, index++});
  return f;
}

// The standard regions with the feet drawn wider so that they overlap at x 20..23 (feet
// together): left_foot x 20..29, right_foot x 10..23, rows 24..29.
RegionMask FeetTogether() {
  cv::Mat m = test::StandardRegionsMat();
  m(cv::Rect(20, 24, 4, 6)) |= cv::Scalar(1 << kLeftFoot);
  m(cv::Rect(16, 24, 8, 6)) |= cv::Scalar(1 << kRightFoot);
  return test::ToRegionMask(m);
}

bool Near(ImagePoint a, ImagePoint b) { return std::abs(a.x - b.x) < 1e-4f && std::abs(a.y - b.y) < 1e-4f; }

TEST(OracleFrame, SharedCandidateGoesWhereTheAssignmentNeedsIt) {
  // Left foot tip (22, 27): candidate A (22, 26) lies in both feet's regions and is the left
  // foot's nearest; C (28, 27) lies in the left foot's only. The right foot (tip (13, 27)) has
  // A alone. Nearest-first (by label or by distance) gives A to the left foot and leaves the
  // right foot without a point; the optimal assignment gives C to the left foot, A to the right.
  const RegionMask regions = FeetTogether();
  TruthFrame truth = test::StandardTruth(0);
  truth.tips[kLeftFoot] = {22, 27};
  const ImagePoint a{22, 26}, c{28, 27};
  const FrameCandidates cands = Candidates(0, {c, a});
  ASSERT_TRUE(InsideRegion(regions, kLeftFoot, a, 2.0) && InsideRegion(regions, kRightFoot, a, 2.0));
  ASSERT_FALSE(InsideRegion(regions, kRightFoot, c, 2.0));
  const TrackFrame f = OracleFrame(truth, regions, &cands, EvalOptions{});
  ASSERT_TRUE(f.present[kLeftFoot] && f.present[kRightFoot]);
  EXPECT_TRUE(Near(f.position[kLeftFoot], c));
  EXPECT_TRUE(Near(f.position[kRightFoot], a));
  // No candidate reaches the head or the hands: absent (missed detections when scored).
  EXPECT_FALSE(f.present[kHead] || f.present[kLeftHand] || f.present[kRightHand]);

  // With C gone, the one candidate serves one foot only: the one it is nearer to (the left).
  const FrameCandidates only_a = Candidates(0, {a});
  const TrackFrame g = OracleFrame(truth, regions, &only_a, EvalOptions{});
  EXPECT_TRUE(g.present[kLeftFoot]);
  EXPECT_FALSE(g.present[kRightFoot]);
  EXPECT_TRUE(Near(g.position[kLeftFoot], a));
}

TEST(OracleFrame, NearestOfSeveralHiddenAndUnscoredAbsent) {
  const RegionMask regions = test::StandardRegions();
  TruthFrame truth = test::StandardTruth(0);
  truth.tips[kHead] = {20, 1};
  truth.visible[kRightHand] = false;  // hidden: absent even with a candidate on it
  const FrameCandidates cands =
      Candidates(0, {{20, 4}, {21, 1}, Centre(kRightHand), Centre(kLeftHand), {20, 15}, Centre(kLeftFoot)});
  EvalOptions options;
  options.scored[kLeftFoot] = false;  // unscored: absent too
  const TrackFrame f = OracleFrame(truth, regions, &cands, options);
  ASSERT_TRUE(f.present[kHead]);
  EXPECT_TRUE(Near(f.position[kHead], {21, 1}));  // 1 px from the tip, not (20, 4) at 3 px
  EXPECT_TRUE(f.present[kLeftHand]);
  EXPECT_FALSE(f.present[kRightHand]);
  EXPECT_FALSE(f.present[kLeftFoot]);
  EXPECT_FALSE(f.present[kRightFoot]);  // visible, but no candidate in its region
  // No candidates at all, or a null frame: nothing placed.
  EXPECT_FALSE(OracleFrame(truth, regions, nullptr, options).present[kHead]);
  const FrameCandidates none = Candidates(0, {});
  EXPECT_FALSE(OracleFrame(truth, regions, &none, options).present[kHead]);
}

TEST(OracleFrame, ToleranceWidensTheRegions) {
  const RegionMask regions = test::StandardRegions();
  const TruthFrame truth = test::StandardTruth(0);
  const FrameCandidates cands = Candidates(0, {{20, 8}});  // 3 px below the head region
  EvalOptions tight, loose;
  loose.tolerance_px = 3;
  EXPECT_FALSE(OracleFrame(truth, regions, &cands, tight).present[kHead]);
  EXPECT_TRUE(OracleFrame(truth, regions, &cands, loose).present[kHead]);
}

// The oracle's track scored by the metric: exact error counts.
TEST(OracleTrack, ScoredByTheMetricGivesTheExpectedErrors) {
  // Frame 0 (feet together): head, left hand and both feet reached, the right hand visible
  // without a candidate. Frame 1: no candidate rows, every label visible. Frame 2: every
  // label on its centre, a stray candidate in no region.
  std::vector<TruthFrame> truth = {test::StandardTruth(0), test::StandardTruth(1), test::StandardTruth(2)};
  truth[0].tips[kLeftFoot] = {22, 27};
  const std::vector<RegionMask> regions = {FeetTogether(), test::StandardRegions(), test::StandardRegions()};
  const std::vector<FrameCandidates> cands = {
      Candidates(0, {Centre(kHead), Centre(kLeftHand), {28, 27}, {22, 26}}),
      Candidates(2, {Centre(kHead), Centre(kLeftHand), Centre(kRightHand), Centre(kLeftFoot), Centre(kRightFoot), {20, 15}}),
  };
  auto track = OracleTrack(truth, regions, cands, EvalOptions{}, "c.csv");
  ASSERT_TRUE(track.ok()) << track.status().message();
  EXPECT_EQ(track->source, "c.csv");
  ASSERT_EQ(track->frames.size(), 2u);  // frame 1 has no label
  TrackScorer scorer{EvalOptions{}};
  for (size_t i = 0; i < truth.size(); ++i) {
    const TrackFrame* rows = nullptr;
    for (const TrackFrame& f : track->frames) rows = f.frame == truth[i].frame ? &f : rows;
    scorer.Add(truth[i], regions[i], rows);
  }
  const EvalReport r = scorer.Finish();
  EXPECT_EQ(r.label_errors, 0);  // the oracle never misplaces a label
  EXPECT_EQ(r.missed_detections, 6);  // frame 0: right hand; frame 1: all five
  EXPECT_EQ(r.labels[kRightHand].missed_detections, 2);
  EXPECT_DOUBLE_EQ(r.labels[kRightHand].error_rate_percent, 200.0 / 3);
  EXPECT_DOUBLE_EQ(r.labels[kHead].error_rate_percent, 100.0 / 3);
  EXPECT_DOUBLE_EQ(r.average_error_rate_percent, (100.0 / 3) * 6 / 5);
  EXPECT_EQ(r.swaps.hands + r.swaps.feet, 0);
}

TEST(OracleTrack, ErrorsNameTheSource) {
  const std::vector<TruthFrame> truth = {test::StandardTruth(0), test::StandardTruth(2)};
  const std::vector<RegionMask> regions = {test::StandardRegions(), test::StandardRegions()};
  const auto message = [&](const std::vector<FrameCandidates>& c, const std::vector<RegionMask>& r, const EvalOptions& o) {
    auto t = OracleTrack(truth, r, c, o, "c.csv");
    return t.ok() ? std::string("ok") : t.status().message();
  };
  EXPECT_NE(message({Candidates(1, {})}, regions, {}).find("c.csv: candidate frame 1 is not in the ground truth"),
            std::string::npos);
  EXPECT_NE(message({Candidates(2, {}), Candidates(0, {})}, regions, {}).find("strictly increasing"), std::string::npos);
  EXPECT_NE(message({}, {test::StandardRegions()}, {}).find("1 region masks for 2 truth frames"), std::string::npos);
  EvalOptions bad;
  bad.tolerance_px = -1;
  EXPECT_NE(message({}, regions, bad).find("tolerance_px"), std::string::npos);
  EXPECT_EQ(message({Candidates(2, {Centre(kHead)})}, regions, {}), "ok");
}

// Brute force: every injective choice of a column per row.
double BruteForceCost(const std::vector<double>& cost, int rows, int columns) {
  std::vector<int> order(static_cast<size_t>(columns));
  for (int j = 0; j < columns; ++j) order[static_cast<size_t>(j)] = j;
  double best = std::numeric_limits<double>::infinity();
  std::function<void(int, std::vector<char>&, double)> go = [&](int r, std::vector<char>& used, double sum) {
    if (r == rows) {
      best = std::min(best, sum);
      return;
    }
    for (int j = 0; j < columns; ++j) {
      if (used[static_cast<size_t>(j)]) continue;
      used[static_cast<size_t>(j)] = 1;
      go(r + 1, used, sum + cost[static_cast<size_t>(r * columns + j)]);
      used[static_cast<size_t>(j)] = 0;
    }
  };
  std::vector<char> used(static_cast<size_t>(columns), 0);
  go(0, used, 0);
  return best;
}

TEST(MinCostAssignment, MatchesBruteForce) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = std::uniform_int_distribution<int>(0, 5)(rng);
    const int columns = rows + std::uniform_int_distribution<int>(0, 3)(rng);
    std::vector<double> cost(static_cast<size_t>(rows * columns));
    for (double& c : cost) {
      // Small integers make ties common; some pairs are forbidden (1e9), as in the oracle.
      const int v = std::uniform_int_distribution<int>(0, 12)(rng);
      c = v == 12 ? 1e9 : v;
    }
    const std::vector<int> chosen = MinCostAssignment(cost, rows, columns);
    ASSERT_EQ(chosen.size(), static_cast<size_t>(rows));
    double sum = 0;
    std::vector<int> sorted = chosen;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "a column used twice";
    for (int r = 0; r < rows; ++r) {
      ASSERT_GE(chosen[static_cast<size_t>(r)], 0);
      ASSERT_LT(chosen[static_cast<size_t>(r)], columns);
      sum += cost[static_cast<size_t>(r * columns + chosen[static_cast<size_t>(r)])];
    }
    EXPECT_DOUBLE_EQ(sum, BruteForceCost(cost, rows, columns)) << "trial " << trial;
  }
}

// The scenario folder's track (40 % average) beside an oracle whose candidates sit on every
// region centre in frames 0-2 and are absent in frame 3 (four visible labels missed there).
class OracleView : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = geomocap::test::MakeTempDir("eval-oracle");
    test::WriteView(dir_, test::ScenarioTruth());
    auto t = ParseTrackCsv(test::ScenarioTrackCsv(), "track.csv");
    ASSERT_TRUE(t.ok());
    track_ = *t;
    for (int f = 0; f < 3; ++f) {
      candidates_.push_back(Candidates(f, {Centre(kHead), Centre(kLeftHand), Centre(kRightHand), Centre(kLeftFoot),
                                           Centre(kRightFoot)}));
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  Track track_;
  std::vector<FrameCandidates> candidates_;
};

TEST_F(OracleView, LossIsTheErrorAboveTheOracle) {
  auto r = EvaluateTrackWithOracle(dir_, track_, candidates_, EvalOptions{}, "c.csv");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->has_oracle);
  EXPECT_EQ(r->oracle_source, "c.csv");
  EXPECT_EQ(r->visibility_rule, "protrusion");
  EXPECT_EQ(r->truth_version, 2);
  // The labeller: head 25, left hand 75, right hand 50, feet 25 % (metric_test.cc's tally).
  const double rate[kNumLabels] = {25, 75, 50, 25, 25};
  const double oracle[kNumLabels] = {0, 25, 25, 25, 25};  // frame 3 only; its head is hidden
  for (int k = 0; k < kNumLabels; ++k) {
    const LabelScore& l = r->labels[static_cast<size_t>(k)];
    EXPECT_DOUBLE_EQ(l.error_rate_percent, rate[k]) << kLabelNames[static_cast<size_t>(k)];
    EXPECT_DOUBLE_EQ(l.oracle_error_rate_percent, oracle[k]) << kLabelNames[static_cast<size_t>(k)];
    EXPECT_DOUBLE_EQ(l.loss_percent, rate[k] - oracle[k]) << kLabelNames[static_cast<size_t>(k)];
  }
  EXPECT_DOUBLE_EQ(r->average_error_rate_percent, 40.0);
  EXPECT_DOUBLE_EQ(r->average_oracle_error_rate_percent, 20.0);
  EXPECT_DOUBLE_EQ(r->average_loss_percent, 20.0);
  // Frame 2 swaps the hands after frame 0 had them right: one swap event in four frames.
  EXPECT_EQ(r->swaps.hands, 1);
  EXPECT_EQ(r->swaps.feet, 0);
  EXPECT_DOUBLE_EQ(r->swaps.per_100_frames, 25.0);
  // Twelve of the thirteen labels sit on a candidate: no warning about the dump.
  for (const std::string& w : r->warnings) EXPECT_EQ(w.find("lie on a candidate"), std::string::npos) << w;
  // Without candidates the oracle fields stay empty.
  auto plain = EvaluateTrack(dir_, track_, EvalOptions{});
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->has_oracle);
  EXPECT_TRUE(std::isnan(plain->average_loss_percent));
  EXPECT_TRUE(std::isnan(plain->labels[kHead].oracle_error_rate_percent));
}

TEST_F(OracleView, UnscoredLabelsHaveNoOracleAndAWrongDumpIsFlagged) {
  EvalOptions options;
  options.scored[kLeftFoot] = options.scored[kRightFoot] = false;
  // Candidates everywhere but on the track's labels.
  std::vector<FrameCandidates> elsewhere;
  for (int f = 0; f < 4; ++f) elsewhere.push_back(Candidates(f, {{1, 1}, {39, 29}}));
  auto r = EvaluateTrackWithOracle(dir_, track_, elsewhere, options, "other.csv");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(std::isnan(r->labels[kLeftFoot].oracle_error_rate_percent));
  EXPECT_TRUE(std::isnan(r->labels[kLeftFoot].loss_percent));
  EXPECT_FALSE(r->swaps.feet_scored);
  // No candidate in any region: the oracle misses every visible scored label.
  EXPECT_DOUBLE_EQ(r->labels[kHead].oracle_error_rate_percent, 75.0);
  EXPECT_DOUBLE_EQ(r->average_oracle_error_rate_percent, (75.0 + 100 + 100) / 3);
  bool flagged = false;
  for (const std::string& w : r->warnings) flagged |= w.find("other.csv") != std::string::npos;
  EXPECT_TRUE(flagged);
}

TEST_F(OracleView, CandidateFramesMustBeInTheTruthAndSorted) {
  std::vector<FrameCandidates> far = candidates_;
  far.push_back(Candidates(9, {}));
  auto r = EvaluateTrackWithOracle(dir_, track_, far, EvalOptions{}, "c.csv");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("c.csv: candidate frame 9 is not in the ground truth"), std::string::npos)
      << r.status().message();
  std::vector<FrameCandidates> unsorted = {candidates_[1], candidates_[0]};
  r = EvaluateTrackWithOracle(dir_, track_, unsorted, EvalOptions{}, "c.csv");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("strictly increasing"), std::string::npos) << r.status().message();
}

TEST(CandidateScorer, ReportsTheOracleOfItsCandidates) {
  CandidateScorer scorer{EvalOptions{}};
  const FrameCandidates c = Candidates(0, {Centre(kHead), Centre(kLeftFoot)});
  scorer.Add(test::StandardTruth(0), test::StandardRegions(), &c);
  scorer.Add(test::StandardTruth(1), test::StandardRegions(), nullptr);
  const CandidateReport r = scorer.Finish();
  // Frame 0: three of five visible labels without a candidate; frame 1: all five.
  EXPECT_EQ(r.oracle.missed_detections, 8);
  EXPECT_EQ(r.oracle.label_errors, 0);
  EXPECT_DOUBLE_EQ(r.oracle.average_error_rate_percent, 80.0);
}

}  // namespace
}  // namespace geomocap::eval
