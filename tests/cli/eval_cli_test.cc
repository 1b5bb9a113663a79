// `geomocap eval` end to end on a hand-made view folder, and its bad-input paths: a message
// naming the file, the exit code, and no output file left behind.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.h"
#include "eval/truth_fixture.h"
#include "geomocap/io/candidates_csv.h"
#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;

using test::CountFiles;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::MakeTempDir("eval-cli");
    view_ = dir_ / "front";
    eval::test::WriteView(view_, eval::test::ScenarioTruth());
    track_ = dir_ / "track.csv";
    std::ofstream(track_) << eval::test::ScenarioTrackCsv();
    out_ = dir_ / "out";
    fs::create_directories(out_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, view_, track_, out_;
};

TEST_F(EvalCli, MarkdownToStdout) {
  const auto r = test::RunCli("eval --truth " + view_.string() + " --track " + track_.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| left_hand | 1 | 2 | 75.00 | 50.00 | 15.00 |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| **average** | 3 | 5 | **40.00** | 30.00 |"), std::string::npos) << r.output;
}

TEST_F(EvalCli, JsonToFileWithTolerance) {
  const fs::path out = out_ / "report.json";
  const auto r = test::RunCli("eval --truth " + view_.string() + " --track " + track_.string() +
                              " --format json --tolerance 0 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;
  const auto j = nlohmann::json::parse(Slurp(out));
  EXPECT_EQ(j["kind"], "track");
  EXPECT_DOUBLE_EQ(j["tolerance_px"].get<double>(), 0.0);
  EXPECT_EQ(j["labels"]["left_hand"]["missed_detections"], 2);
  EXPECT_DOUBLE_EQ(j["average"]["error_rate_percent"].get<double>(), 40.0);
  EXPECT_EQ(CountFiles(out_), 1u);  // no temporary file beside it
}

TEST_F(EvalCli, CandidatesAndWarnings) {
  FrameCandidates f;
  f.frame = 1;
  f.candidates = {{eval::test::Centre(eval::kHead), 50, 0}, {{20, 15}, 2, 9}};
  std::string text = std::string(io::kCandidatesCsvHeader) + "\n";
  io::AppendCandidateRows(f, &text);
  std::ofstream(dir_ / "c.csv") << text;
  const auto r = test::RunCli("eval --truth " + view_.string() + " --candidates " + (dir_ / "c.csv").string() +
                              " --format JSON");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["kind"], "candidates");
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["overall"]["candidates"], 2);
  EXPECT_EQ(j["overall"]["candidates_outside"], 1);
  EXPECT_EQ(j["labels"]["head"]["detected"], 1);
  EXPECT_EQ(j["labels"]["head"]["visible_frames"], 3);

  // Noise rows are skipped with a warning on stderr; --quiet silences it.
  std::ofstream(track_, std::ios::app) << "0,noise,9,9,1\n";
  const auto warned = test::RunCli("eval --truth " + view_.string() + " --track " + track_.string() +
                                   " --out " + (out_ / "r.md").string());
  ASSERT_EQ(warned.exit_code, 0) << warned.output;
  EXPECT_NE(warned.output.find("eval: warning:"), std::string::npos) << warned.output;
  const auto quiet = test::RunCli("eval -q --truth " + view_.string() + " --track " + track_.string() +
                                  " --out " + (out_ / "r.md").string());
  EXPECT_TRUE(quiet.output.empty()) << quiet.output;
}

TEST_F(EvalCli, OracleFromTheTrackSiblingDumpOrAlone) {
  // Candidates on every region centre in frames 0-2 (frame 3 has none): the oracle misses the
  // four visible labels of frame 3 only, 20 % on average; the track's 40 % is 20 points of loss.
  std::string text = std::string(io::kCandidatesCsvHeader) + "\n";
  for (int frame = 0; frame < 3; ++frame) {
    FrameCandidates f;
    f.frame = frame;
    for (int k = 0; k < eval::kNumLabels; ++k) f.candidates.push_back({eval::test::Centre(k), 10, k});
    io::AppendCandidateRows(f, &text);
  }
  std::ofstream(dir_ / "track.candidates.csv") << text;
  const std::string expected_row = "| left_hand | 1 | 2 | 75.00 | 25.00 | 50.00 | 50.00 | 15.00 |";
  const std::string expected_average = "| **average** | 3 | 5 | **40.00** | 20.00 | **20.00** | 30.00 |";
  // --oracle finds X.candidates.csv beside the track X.csv.
  const auto found = test::RunCli("eval --oracle --truth " + view_.string() + " --track " + track_.string());
  ASSERT_EQ(found.exit_code, 0) << found.output;
  EXPECT_NE(found.output.find(expected_row), std::string::npos) << found.output;
  EXPECT_NE(found.output.find(expected_average), std::string::npos) << found.output;
  EXPECT_NE(found.output.find("Swap events: 1 hands, 0 feet (25.00 per 100 frames)"), std::string::npos) << found.output;
  // --track with --candidates names the dump; the same table.
  fs::rename(dir_ / "track.candidates.csv", dir_ / "seen.csv");
  const auto named = test::RunCli("eval --truth " + view_.string() + " --track " + track_.string() + " --candidates " +
                                  (dir_ / "seen.csv").string() + " --format json");
  ASSERT_EQ(named.exit_code, 0) << named.output;
  const auto j = nlohmann::json::parse(named.output.substr(named.output.find('{')));
  EXPECT_DOUBLE_EQ(j["average"]["oracle_error_rate_percent"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(j["average"]["loss_percent"].get<double>(), 20.0);
  EXPECT_EQ(j["oracle"]["candidates"], (dir_ / "seen.csv").string());
  // --frames-out: one row per frame and label, the track's outcome beside the oracle's; their
  // counts are the table's (3 label errors and 5 missed; the oracle misses frame 3's 4 visible).
  const fs::path frames = dir_ / "frames.csv";
  const auto per_frame = test::RunCli("eval --truth " + view_.string() + " --track " + track_.string() + " --candidates " +
                                      (dir_ / "seen.csv").string() + " --frames-out " + frames.string());
  ASSERT_EQ(per_frame.exit_code, 0) << per_frame.output;
  std::istringstream rows(Slurp(frames));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "frame,label,visible,outcome,x,y,regions,oracle_outcome,oracle_x,oracle_y,tip_x,tip_y");
  int n = 0, label_errors = 0, missed = 0, oracle_missed = 0;
  while (std::getline(rows, line)) {
    std::vector<std::string> f;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) f.push_back(c);
    ASSERT_GE(f.size(), 8u) << line;
    ++n;
    label_errors += f[3] == "label_error";
    missed += f[3] == "missed";
    oracle_missed += f[7] == "missed";
  }
  EXPECT_EQ(n, 4 * eval::kNumLabels);
  EXPECT_EQ(label_errors, 3);
  EXPECT_EQ(missed, 5);
  EXPECT_EQ(oracle_missed, 4);
  // --oracle with the candidates alone: the oracle's own table.
  const auto alone = test::RunCli("eval --oracle --truth " + view_.string() + " --candidates " + (dir_ / "seen.csv").string());
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  EXPECT_NE(alone.output.find("| **average** | 0 | 4 | **20.00** |"), std::string::npos) << alone.output;
  EXPECT_NE(alone.output.find("the oracle labelling of " + (dir_ / "seen.csv").string()), std::string::npos) << alone.output;
}

struct BadRun {
  std::string name;
  std::string args;
  std::string expected;
};

TEST_F(EvalCli, BadInputsFailClearlyAndWriteNothing) {
  const fs::path bad_csv = dir_ / "bad.csv";
  std::ofstream(bad_csv) << "frame,label,x,y\n0,head,1,2\n0,elbow,3,4\n";
  const fs::path far_csv = dir_ / "far.csv";
  std::ofstream(far_csv) << "frame,label,x,y\n12,head,1,2\n";
  const fs::path bad_candidates = dir_ / "cand.csv";
  std::ofstream(bad_candidates) << "frame,index,x,y\n";
  const fs::path far_candidates = dir_ / "far_cand.csv";
  std::ofstream(far_candidates) << io::kCandidatesCsvHeader << "\n0,0,1,2,3,4\n8,0,1,2,3,4\n";
  const fs::path broken_view = dir_ / "broken";
  eval::test::WriteView(broken_view, eval::test::ScenarioTruth());
  std::ofstream(broken_view / "truth.json") << "{\"version\": 1";
  const fs::path no_regions = dir_ / "noregions";
  eval::test::WriteView(no_regions, eval::test::ScenarioTruth());
  fs::remove(eval::RegionMaskPath(no_regions, 3));
  const std::string out = " --out " + (out_ / "r.md").string();
  const fs::path far_seen = dir_ / "far_seen.csv";
  std::ofstream(far_seen) << io::kCandidatesCsvHeader << "\n0,0,20,3,3,4\n7,0,1,2,3,4\n";
  const BadRun runs[] = {
      {"oracle without candidates", "--oracle --truth " + view_.string() + " --track " + track_.string(),
       "--oracle: no candidate dump for '" + track_.string() + "'"},
      {"oracle candidate frame not in truth",
       "--truth " + view_.string() + " --track " + track_.string() + " --candidates " + far_seen.string(),
       far_seen.string() + ": candidate frame 7 is not in the ground truth"},
      {"missing truth.json", "--truth " + (dir_ / "nope").string() + " --track " + track_.string(),
       (dir_ / "nope" / "truth.json").string()},
      {"broken truth.json", "--truth " + broken_view.string() + " --track " + track_.string(),
       (broken_view / "truth.json").string() + ": not valid JSON"},
      {"missing region", "--truth " + no_regions.string() + " --track " + track_.string(), "regions_00003.png"},
      {"malformed csv", "--truth " + view_.string() + " --track " + bad_csv.string(),
       bad_csv.string() + ":3: field 'label': unknown label 'elbow'"},
      {"missing csv", "--truth " + view_.string() + " --track " + (dir_ / "none.csv").string(), "none.csv"},
      {"frame not in truth", "--truth " + view_.string() + " --track " + far_csv.string(),
       far_csv.string() + ": track frame 12 is not in the ground truth"},
      {"bad candidates", "--truth " + view_.string() + " --candidates " + bad_candidates.string(),
       bad_candidates.string() + ":1: expected the header"},
      {"candidate frame not in truth", "--truth " + view_.string() + " --candidates " + far_candidates.string(),
       far_candidates.string() + ": candidate frame 8 is not in the ground truth"},
  };
  for (const BadRun& run : runs) {
    const auto r = test::RunCli("eval " + run.args + out);
    EXPECT_EQ(r.exit_code, 1) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find("geomocap eval: error: "), std::string::npos) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find(run.expected), std::string::npos) << run.name << ": " << r.output;
    EXPECT_EQ(CountFiles(out_), 0u) << run.name << ": output left behind";
  }
}

TEST_F(EvalCli, BadCommandLinesAreUsageErrors) {
  const std::string truth = " --truth " + view_.string();
  const std::string out = " --out " + (out_ / "r.md").string();
  const std::pair<std::string, std::string> runs[] = {
      {"eval --track " + track_.string(), "--truth"},
      {"eval" + truth, "exactly one of --track FILE [--candidates FILE], --candidates FILE, --masks DIR, --plate-difference DIR, "
                       "--pose2d track|truth, --track3d SIDE_VIEW or --pose3d track|truth [--track3d SIDE_VIEW]"},
      {"eval" + truth + " --oracle", "--oracle needs --candidates FILE"},
      {"eval" + truth + " --oracle --pose2d track", "excludes"},
      {"eval" + truth + " --masks x --plate-difference y", "excludes"},
      {"eval" + truth + " --pose2d sideways", "--pose2d"},
      {"eval" + truth + " --pose3d sideways", "--pose3d"},
      {"eval" + truth + " --pose3d track --pose2d track", "excludes"},
      {"eval" + truth + " --pose3d track --height 9", "--height"},
      {"eval" + truth + " --pose2d track --track " + track_.string(), "excludes"},
      {"eval" + truth + " --masks " + track_.string() + " --candidates " + track_.string(), "excludes"},
      {"eval" + truth + " --track " + track_.string() + " --tolerance -1", "--tolerance"},
      {"eval" + truth + " --track " + track_.string() + " --format csv", "--format"},
  };
  for (const auto& [args, expected] : runs) {
    const auto r = test::RunCli(args + out);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << ": " << r.output;
    EXPECT_EQ(CountFiles(out_), 0u) << args;
  }
  const auto unwritable = test::RunCli("eval" + truth + " --track " + track_.string() + " --out /nonexistent-dir/r.md");
  EXPECT_EQ(unwritable.exit_code, 1) << unwritable.output;
  EXPECT_NE(unwritable.output.find("/nonexistent-dir/r.md"), std::string::npos) << unwritable.output;
}

}  // namespace
}  // namespace geomocap
