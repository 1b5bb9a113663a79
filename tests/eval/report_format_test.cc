// Markdown (thesis Table 3.1 layout) and JSON (parsed back) of the scenario reports.
#include "geomocap/eval/report_format.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "eval/truth_fixture.h"

namespace geomocap::eval {
namespace {

using nlohmann::json;

EvalReport ScenarioReport() {
  auto track = ParseTrackCsv(test::ScenarioTrackCsv(), "track.csv");
  EXPECT_TRUE(track.ok());
  const RegionMask regions = test::StandardRegions();
  TrackScorer scorer{EvalOptions{}};
  size_t next = 0;
  for (const TruthFrame& t : test::ScenarioTruth()) {
    const TrackFrame* rows = next < track->frames.size() && track->frames[next].frame == t.frame
                                 ? &track->frames[next++]
                                 : nullptr;
    scorer.Add(t, regions, rows);
  }
  EvalReport r = scorer.Finish();
  r.view = "front";
  return r;
}

TEST(FormatMarkdown, TrackReportIsTheThesisTable) {
  EvalReport r = ScenarioReport();
  r.warnings = {"t.csv: 2 rows labelled 'noise' were skipped"};
  const std::string md = FormatMarkdown(r);
  const char* lines[] = {
      "## Error rates, view front\n",
      "4 frames, regions dilated by 2.00 px.\n",
      "| label | label errors | missed detections | error rate (%) | class-level rate (%) | median px |\n",
      "| --- | ---: | ---: | ---: | ---: | ---: |\n",
      "| head | 1 | 0 | 25.00 | 25.00 | 0.00 |\n",
      "| left_hand | 1 | 2 | 75.00 | 50.00 | 15.00 |\n",
      "| right_hand | 1 | 1 | 50.00 | 25.00 | 0.00 |\n",
      "| left_foot | 0 | 1 | 25.00 | 25.00 | 0.00 |\n",
      "| right_foot | 0 | 1 | 25.00 | 25.00 | 0.00 |\n",
      "| **average** | 3 | 5 | **40.00** | 30.00 | 0.00 |\n",
      "Average error rate: **40.00 %** (class level 30.00 %).\n",
      "> warning: t.csv: 2 rows labelled 'noise' were skipped\n",
  };
  for (const char* line : lines) EXPECT_NE(md.find(line), std::string::npos) << "missing: " << line << "\nin:\n" << md;
}

TEST(FormatMarkdown, OracleAndLossColumnsWhenTheCandidatesAreKnown) {
  EvalReport r = ScenarioReport();
  EvalReport oracle = ScenarioReport();
  for (LabelScore& l : oracle.labels) l.error_rate_percent = 10;
  oracle.average_error_rate_percent = 10;
  oracle.average_class_error_rate_percent = 5;
  AttachOracle(oracle, "c.csv", &r);
  r.truth_version = 2;
  r.visibility_rule = "protrusion";
  const std::string md = FormatMarkdown(r);
  const char* lines[] = {
      "Visibility: the protrusion rule (truth.json version 2). Oracle: the best labelling of the candidates in c.csv",
      "| label | label errors | missed detections | error rate (%) | oracle (%) | loss (%) | class-level rate (%) | median px |\n",
      "| left_hand | 1 | 2 | 75.00 | 10.00 | 65.00 | 50.00 | 15.00 |\n",
      "| **average** | 3 | 5 | **40.00** | 10.00 | **30.00** | 30.00 | 0.00 |\n",
      "; oracle 10.00 %, loss **30.00 %**.\n",
      "Swap events: 1 hands, 0 feet (25.00 per 100 frames).\n",
  };
  for (const char* line : lines) EXPECT_NE(md.find(line), std::string::npos) << "missing: " << line << "\nin:\n" << md;
  const json j = json::parse(FormatJson(r));
  EXPECT_DOUBLE_EQ(j["labels"]["left_hand"]["oracle_error_rate_percent"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j["labels"]["left_hand"]["loss_percent"].get<double>(), 65.0);
  EXPECT_DOUBLE_EQ(j["average"]["oracle_error_rate_percent"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j["average"]["oracle_class_error_rate_percent"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(j["average"]["loss_percent"].get<double>(), 30.0);
  EXPECT_EQ(j["oracle"]["candidates"], "c.csv");
  EXPECT_EQ(j["swaps"]["hands"], 1);
  EXPECT_EQ(j["swaps"]["feet"], 0);
  EXPECT_DOUBLE_EQ(j["swaps"]["per_100_frames"].get<double>(), 25.0);
  EXPECT_EQ(j["truth"]["version"], 2);
  EXPECT_EQ(j["truth"]["visibility"], "protrusion");
  // Without an oracle: no such columns, nulls in JSON.
  const EvalReport plain = ScenarioReport();
  EXPECT_EQ(FormatMarkdown(plain).find("oracle"), std::string::npos);
  const json p = json::parse(FormatJson(plain));
  EXPECT_TRUE(p["oracle"].is_null());
  EXPECT_TRUE(p["average"]["loss_percent"].is_null());
}

TEST(FormatMarkdown, MissingMedianIsADash) {
  EvalReport r = ScenarioReport();
  r.labels[kHead].median_distance_px = std::nan("");
  EXPECT_NE(FormatMarkdown(r).find("| head | 1 | 0 | 25.00 | 25.00 | - |"), std::string::npos);
}

TEST(FormatJson, TrackReportParsesBackWithTheSameNumbers) {
  EvalReport r = ScenarioReport();
  r.labels[kRightFoot].median_distance_px = std::nan("");  // as when never present
  const std::string text = FormatJson(r);
  ASSERT_EQ(text.back(), '\n');
  const json j = json::parse(text);
  EXPECT_EQ(j["kind"], "track");
  EXPECT_EQ(j["view"], "front");
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["track_frames"], 3);
  EXPECT_DOUBLE_EQ(j["tolerance_px"].get<double>(), 2.0);
  ASSERT_EQ(j["labels"].size(), 5u);
  const json& lh = j["labels"]["left_hand"];
  EXPECT_EQ(lh["frames"], 4);
  EXPECT_EQ(lh["visible_frames"], 4);
  EXPECT_EQ(lh["label_errors"], 1);
  EXPECT_EQ(lh["missed_detections"], 2);
  EXPECT_DOUBLE_EQ(lh["error_rate_percent"].get<double>(), 75.0);
  EXPECT_EQ(lh["class_label_errors"], 0);
  EXPECT_EQ(lh["class_missed_detections"], 2);
  EXPECT_DOUBLE_EQ(lh["class_error_rate_percent"].get<double>(), 50.0);
  EXPECT_EQ(lh["distance_samples"], 2);
  EXPECT_DOUBLE_EQ(lh["median_distance_px"].get<double>(), 15.0);
  EXPECT_TRUE(j["labels"]["right_foot"]["median_distance_px"].is_null());
  EXPECT_EQ(j["average"]["label_errors"], 3);
  EXPECT_EQ(j["average"]["missed_detections"], 5);
  EXPECT_DOUBLE_EQ(j["average"]["error_rate_percent"].get<double>(), 40.0);
  EXPECT_DOUBLE_EQ(j["average"]["class_error_rate_percent"].get<double>(), 30.0);
  EXPECT_TRUE(j["warnings"].is_array());
  // Labels appear in region-bit order, so diffs of batch outputs stay readable.
  std::vector<std::string> keys;
  const nlohmann::ordered_json ordered = nlohmann::ordered_json::parse(text);
  for (const auto& [key, value] : ordered["labels"].items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"head", "left_hand", "right_hand", "left_foot", "right_foot"}));
}

CandidateReport SmallCandidateReport() {
  FrameCandidates f;
  f.frame = 0;
  f.candidates = {{test::Centre(kHead), 50, 0}, {{20, 15}, 2, 30}};
  TruthFrame t = test::StandardTruth(0);
  t.visible[kLeftFoot] = false;
  CandidateScorer scorer{EvalOptions{}};
  scorer.Add(t, test::StandardRegions(), &f);
  CandidateReport r = scorer.Finish();
  r.view = "side";
  return r;
}

TEST(FormatMarkdown, CandidateReport) {
  const std::string md = FormatMarkdown(SmallCandidateReport());
  const char* lines[] = {
      "## Candidate extraction, view side\n",
      "| label | visible frames | detected | detected (%) |\n",
      "| head | 1 | 1 | 100.00 |\n",
      "| left_hand | 1 | 0 | 0.00 |\n",
      "| left_foot | 0 | 0 | - |\n",
      "| **overall** | 4 | 1 | **25.00** |\n",
      "2 candidates, 2.00 per frame; 1 (50.00 %) in no region.\n",
      "Oracle labelling of these candidates (the floor of any labeller): average error rate **60.00 %**",
  };
  for (const char* line : lines) EXPECT_NE(md.find(line), std::string::npos) << "missing: " << line << "\nin:\n" << md;
}

TEST(FormatJson, CandidateReportParsesBack) {
  const json j = json::parse(FormatJson(SmallCandidateReport()));
  EXPECT_EQ(j["kind"], "candidates");
  EXPECT_EQ(j["view"], "side");
  EXPECT_EQ(j["frames"], 1);
  EXPECT_EQ(j["labels"]["head"]["detected"], 1);
  EXPECT_DOUBLE_EQ(j["labels"]["head"]["detected_percent"].get<double>(), 100.0);
  EXPECT_TRUE(j["labels"]["left_foot"]["detected_percent"].is_null());
  EXPECT_EQ(j["overall"]["visible_frames"], 4);
  EXPECT_EQ(j["overall"]["detected"], 1);
  EXPECT_DOUBLE_EQ(j["overall"]["detected_percent"].get<double>(), 25.0);
  EXPECT_EQ(j["overall"]["candidates"], 2);
  EXPECT_EQ(j["overall"]["candidates_outside"], 1);
  EXPECT_DOUBLE_EQ(j["overall"]["outside_percent"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(j["overall"]["mean_candidates_per_frame"].get<double>(), 2.0);
  // The oracle on these candidates: the head reached, the other three visible labels missed.
  EXPECT_DOUBLE_EQ(j["overall"]["oracle_error_rate_percent"].get<double>(), 60.0);
  EXPECT_EQ(j["oracle"]["kind"], "track");
  EXPECT_EQ(j["oracle"]["average"]["missed_detections"], 3);
}

TEST(FormatJson, InvalidUtf8InAViewNameDoesNotThrow) {
  EvalReport r = ScenarioReport();
  r.view = "fr\xff" "ont";
  const std::string text = FormatJson(r);
  EXPECT_NO_THROW({ const json parsed = json::parse(text); });
}

}  // namespace
}  // namespace geomocap::eval
