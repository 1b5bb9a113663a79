// `geomocap batch eval`'s tables: each row's cells as measured, '-' for what was not measured,
// and the mean rows per group (clean, noisy, all) over the views that have each column.
#include "geomocap/evaluation/batch_tables.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace geomocap::pipeline {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

eval::CandidateReport Report(int frames, double head, double all, double candidates) {
  eval::CandidateReport r;
  r.frames = frames;
  for (auto& l : r.labels) l.detected_percent = kNaN;
  r.labels[0].detected_percent = head;
  r.detected_percent = all;
  r.outside_percent = 10;
  r.mean_candidates_per_frame = candidates;
  r.oracle.average_error_rate_percent = 100 - all;
  return r;
}

// The line of `md` that starts with `prefix` ("" when none).
std::string Line(const std::string& md, const std::string& prefix) {
  for (size_t at = 0; at < md.size();) {
    const size_t end = md.find('\n', at);
    const std::string line = md.substr(at, end - at);
    if (line.starts_with(prefix)) return line;
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return "";
}

TEST(BatchTables, ExtractionRowsAndMeansPerGroup) {
  std::vector<ExtractionTableRow> rows;
  rows.push_back({"walk", "front", Report(10, 90, 80, 4), 1.5, false});
  rows.push_back({"walk", "side", Report(20, 70, 60, 6), 2.5, false});
  rows.push_back({"dodge", "front", Report(30, kNaN, 40, 8), 3.5, true});
  BatchTableSettings settings;
  settings.h_fraction = 0.05f;
  settings.tolerance_px = 4;
  const std::string md = ExtractionSummaryMarkdown(rows, settings);
  EXPECT_NE(md.find("candidates mode, H = 0.05 x silhouette height, region tolerance 4 px"), std::string::npos) << md;
  // A row: its frames, head, the other labels not measured ('-'), all, outside, candidates,
  // oracle, ms.
  EXPECT_EQ(Line(md, "| walk | front |"), "| walk | front | 10 | 90.0 | - | - | - | - | 80.0 | 10.0 | 4.00 | 20.0 | 1.500 |");
  // Clean: the two walk views, frames summed, each column's mean.
  EXPECT_EQ(Line(md, "| **mean, clean"), "| **mean, clean (2 views)** | | 30 | 80.0 | - | - | - | - | 70.0 | 10.0 | 5.00 | 30.0 | 2.000 |");
  // Noisy: its one view, whose head was never visible.
  EXPECT_EQ(Line(md, "| **mean, noisy"), "| **mean, noisy (1 views)** | | 30 | - | - | - | - | - | 40.0 | 10.0 | 8.00 | 60.0 | 3.500 |");
  // All: the head's mean over the two views that have it, the rest over three.
  EXPECT_EQ(Line(md, "| **mean, all"), "| **mean, all (3 views)** | | 60 | 80.0 | - | - | - | - | 60.0 | 10.0 | 6.00 | 40.0 | 2.500 |");
}

TEST(BatchTables, TrackCaptionSaysWhichLabellerAndItsOptions) {
  TrackTableRow row;
  row.sequence = "walk";
  row.view = "front";
  row.profile = "default";
  row.report.frames = 12;
  for (auto& l : row.report.labels) l.error_rate_percent = 5;
  row.report.average_error_rate_percent = 5;
  row.timing.tracker_ms_per_frame = 0.25;
  BatchTableSettings settings;
  settings.hold_frames = 7;
  settings.swap_repair = false;
  std::string md = TrackSummaryMarkdown({row}, settings);
  EXPECT_NE(md.find("Bayesian tracking, frame by frame"), std::string::npos);
  EXPECT_NE(md.find("hold 7 frames, joined feet on, swap repair off, One Euro off"), std::string::npos) << md;
  EXPECT_EQ(Line(md, "| walk | front | default | 12 | 5.0 | 5.0 | 5.0 | 5.0 | 5.0 | 5.0 |").empty(), false) << md;
  EXPECT_NE(Line(md, "| walk |").find("| 0.2500 |"), std::string::npos) << md;
  settings.sequence = true;
  md = TrackSummaryMarkdown({row}, settings);
  EXPECT_NE(md.find("Sequence labelling (label/sequence.h"), std::string::npos);
  EXPECT_EQ(md.find("Bayesian tracking"), std::string::npos);
}

TEST(BatchTables, IntraRowsCarryReliabilityAndTimes) {
  IntraTableRow row;
  row.sequence = "walk";
  row.view = "side";
  row.report.frames = 3;
  row.mean_reliability = 8.5;
  row.extraction_ms = 1.25;
  row.skeleton_ms = 2;
  const std::string md = IntraSummaryMarkdown({row}, BatchTableSettings{});
  const std::string line = Line(md, "| walk | side |");
  ASSERT_FALSE(line.empty()) << md;
  EXPECT_TRUE(line.ends_with("| 8.50 | 1.250 | 2.000 |")) << line;
  EXPECT_EQ(Line(md, "| **mean, noisy").size(), 0u);  // no noisy view, no noisy mean row
}

}  // namespace
}  // namespace geomocap::pipeline
