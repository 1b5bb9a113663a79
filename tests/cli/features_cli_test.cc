// `geomocap features` end to end, and its bad-input paths: clear message, non-zero exit,
// no partial output.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_runner.h"
#include "geomocap/io/candidates_csv.h"
#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;

fs::path SampleMasks() { return test::SourceDir() / "examples" / "sample_masks" / "masks"; }

using test::CountFiles;

TEST(FeaturesCli, SampleMasksToCsvAndDebugImages) {
  const fs::path out = test::MakeTempDir("cli");
  const auto r = test::RunCli("features --masks " + SampleMasks().string() + " --out " + (out / "c.csv").string() +
                              " --debug-dir " + (out / "debug").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("48 frames"), std::string::npos) << r.output;
  auto frames = io::ReadCandidatesCsv(out / "c.csv");
  ASSERT_TRUE(frames.ok()) << frames.status().message();
  ASSERT_EQ(frames->size(), 48u);  // every sample frame has candidates
  for (const FrameCandidates& f : *frames) {
    EXPECT_GE(f.candidates.size(), 3u) << "frame " << f.frame;
    EXPECT_LE(f.candidates.size(), 9u) << "frame " << f.frame;
  }
  EXPECT_EQ(CountFiles(out / "debug"), 48u);
  const cv::Mat panel = cv::imread((out / "debug" / "features_00010.png").string());
  EXPECT_GT(panel.cols, panel.rows);
  fs::remove_all(out);
}

TEST(FeaturesCli, IntraModeAndEveryGeodesicMethod) {
  const fs::path out = test::MakeTempDir("cli");
  for (const char* method : {"slices", "exact", "morph"}) {
    const auto r = test::RunCli("features --quiet --mode intra --geodesic " + std::string(method) + " --masks '" +
                                (SampleMasks() / "mask_00*.png").string() + "' --out " + (out / "c.csv").string());
    ASSERT_EQ(r.exit_code, 0) << method << ": " << r.output;
    EXPECT_TRUE(r.output.empty()) << "--quiet printed: " << r.output;
    auto frames = io::ReadCandidatesCsv(out / "c.csv");
    ASSERT_TRUE(frames.ok());
    EXPECT_EQ(frames->size(), 10u);
    for (const FrameCandidates& f : *frames) EXPECT_LE(f.candidates.size(), 5u);
  }
  fs::remove_all(out);
}

TEST(FeaturesCli, ReportsDroppedBlobs) {
  const fs::path dir = test::MakeTempDir("cli-blobs");
  cv::Mat m = cv::Mat::zeros(60, 80, CV_8UC1);
  m(cv::Rect(10, 10, 30, 40)).setTo(255);
  m(cv::Rect(60, 5, 4, 4)).setTo(255);  // a 16-pixel speck beside the person
  cv::imwrite((dir / "a.png").string(), m);
  cv::imwrite((dir / "b.png").string(), m);
  const auto r = test::RunCli("features --masks '" + (dir / "*.png").string() + "' --out " + (dir / "c.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 frames had extra blobs (2 blobs, 32 pixels dropped)"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

struct BadRun {
  std::string name;
  std::string masks;
  std::string expected;
};

TEST(FeaturesCli, BadInputsFailClearlyAndWriteNothing) {
  const fs::path dir = test::MakeTempDir("cli-bad");
  const fs::path text_file = dir / "text" / "frame_000.png";
  fs::create_directories(text_file.parent_path());
  std::ofstream(text_file) << "not an image";
  const fs::path sizes = dir / "sizes";
  fs::create_directories(sizes);
  cv::imwrite((sizes / "a_0.png").string(), cv::Mat::zeros(20, 30, CV_8UC1));
  cv::imwrite((sizes / "a_1.png").string(), cv::Mat::zeros(20, 30, CV_8UC1));
  cv::imwrite((sizes / "a_2.png").string(), cv::Mat::zeros(21, 30, CV_8UC1));
  const BadRun runs[] = {
      {"non-image", text_file.parent_path().string(), "frame_000.png': not a readable image file"},
      {"empty glob", "'" + (dir / "*.png").string() + "'", "matches no file"},
      {"missing", (dir / "nope").string(), "nope"},
      {"size change", sizes.string(), "a_2.png': size 30x21 differs from the sequence's 30x20"},
  };
  const fs::path out = dir / "out";
  fs::create_directories(out);
  for (const BadRun& run : runs) {
    const auto r = test::RunCli("features --masks " + run.masks + " --out " + (out / "c.csv").string());
    EXPECT_EQ(r.exit_code, 1) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find(run.expected), std::string::npos) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << run.name;
    EXPECT_EQ(CountFiles(out), 0u) << run.name << ": partial output left behind";
  }
  fs::remove_all(dir);
}

TEST(FeaturesCli, BadOptionsAreUsageErrors) {
  const auto missing = test::RunCli("features --out /tmp/x.csv");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("--masks"), std::string::npos);
  const auto method = test::RunCli("features --masks " + SampleMasks().string() + " --out /tmp/x.csv --geodesic fast");
  EXPECT_EQ(method.exit_code, 2) << method.output;
  const auto element = test::RunCli("features --masks " + SampleMasks().string() +
                                    " --out /tmp/geomocap-never.csv --geodesic morph --se-size 4");
  EXPECT_EQ(element.exit_code, 1) << element.output;
  EXPECT_NE(element.output.find("odd"), std::string::npos) << element.output;
  EXPECT_FALSE(fs::exists("/tmp/geomocap-never.csv"));
  const auto unwritable = test::RunCli("features --masks " + SampleMasks().string() + " --out /nonexistent-dir/c.csv");
  EXPECT_EQ(unwritable.exit_code, 1);
  EXPECT_NE(unwritable.output.find("/nonexistent-dir/c.csv"), std::string::npos) << unwritable.output;
}

// Ctrl-C in the middle of a long run: exit code 130 and no file in the output folder.
TEST(FeaturesCli, InterruptLeavesNoPartialOutput) {
  const fs::path dir = test::MakeTempDir("cli-int");
  const fs::path masks = dir / "masks";
  fs::create_directories(masks);
  // Large frames with the slow morphological method: seconds of work to interrupt.
  cv::Mat big = cv::Mat::zeros(720, 1280, CV_8UC1);
  big(cv::Rect(100, 100, 1000, 520)).setTo(255);
  for (int i = 0; i < 40; ++i) cv::imwrite((masks / ("m" + std::to_string(i) + ".png")).string(), big);
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const std::string csv = (out / "c.csv").string();
  const std::string masks_arg = masks.string();
  std::vector<std::string> args = {GEOMOCAP_CLI, "features", "--quiet", "--geodesic", "morph",
                                   "--masks", masks_arg, "--out", csv, "--debug-dir", (out / "dbg").string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, GEOMOCAP_CLI, nullptr, nullptr, argv.data(), environ), 0);
  // Wait until the run is under way (its first debug image exists), then interrupt it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(out / "dbg" / "features_00000.png") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  // Debug images already finished stay (each is complete); the CSV and any temporary file do not.
  for (const auto& e : fs::directory_iterator(out)) EXPECT_EQ(e.path().filename(), "dbg") << e.path();
  for (const auto& e : fs::directory_iterator(out / "dbg")) {
    EXPECT_EQ(e.path().filename().string().rfind(".", 0), std::string::npos) << "temporary file left: " << e.path();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap
