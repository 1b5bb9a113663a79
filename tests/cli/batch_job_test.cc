// batch capture's per-clip files: a failed job's outputs and this process's temporaries removed,
// its log and other clips' files kept; a report's figures read, what it lacks left unknown.
#include "batch_job.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "support/test_paths.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

TEST(BatchJob, LeftoversOfOneClipGoTheLogAndOtherClipsStay) {
  const fs::path out = test::MakeTempDir("batch_job_leftovers");
  const std::string pid = std::to_string(::getpid());
  const ClipPaths a = PathsFor(out, "a");
  const ClipPaths b = PathsFor(out, "b");
  for (const fs::path& f : {a.bvh, a.glb, a.report, a.log, a.done, b.bvh, b.done}) std::ofstream(f) << "x";
  const fs::path mine = out / (".a.tmp-" + pid + "-3.bvh");
  const fs::path other_process = out / ".a.tmp-1-3.bvh";  // pid 1 is never this test
  const fs::path other_clip = out / (".b.tmp-" + pid + "-1.glb");
  for (const fs::path& f : {mine, other_process, other_clip}) std::ofstream(f) << "x";
  RemoveJobLeftovers(out, "a");
  for (const fs::path& f : {a.bvh, a.glb, a.report, a.done, mine}) EXPECT_FALSE(fs::exists(f)) << f;
  for (const fs::path& f : {a.log, b.bvh, b.done, other_process, other_clip}) EXPECT_TRUE(fs::exists(f)) << f;
  fs::remove_all(out);
}

TEST(BatchJob, ReportFiguresAndWhatTheReportLacks) {
  const fs::path out = test::MakeTempDir("batch_job_report");
  const fs::path report = out / "a.report.json";
  std::ofstream(report) << R"({"frames": 90, "summary": {"silhouette_lost_frames": 2, "merged_frames": 0, "inferred_frames": "many"}})";
  ClipOutcome o;
  ReadReportFigures(report, &o);
  EXPECT_EQ(o.frames, 90);
  EXPECT_EQ(o.lost, 2);
  EXPECT_EQ(o.merged, 0);
  EXPECT_EQ(o.inferred, -1);  // not an integer: unknown
  std::ofstream(report, std::ios::trunc) << "not json";
  ClipOutcome none;
  ReadReportFigures(report, &none);
  EXPECT_EQ(none.frames, -1);
  EXPECT_EQ(none.lost, -1);
  fs::remove_all(out);
}

TEST(BatchJob, ShellQuoteOnlyWhatNeedsIt) {
  EXPECT_EQ(ShellQuote("clip_01.mp4"), "clip_01.mp4");
  EXPECT_EQ(ShellQuote("my clip.mp4"), "'my clip.mp4'");
  EXPECT_EQ(ShellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(ShellQuote(""), "''");
}

}  // namespace
}  // namespace geomocap::cli
