// geomocap label end to end: the bundled sample masks to a track that eval reads, debug images,
// and bad inputs (exit code, the file named, nothing left behind).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "cli_runner.h"
#include "geomocap/eval/track_csv.h"
#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;
fs::path SampleMasks() { return test::SourceDir() / "examples" / "sample_masks" / "masks"; }

TEST(LabelCli, SampleMasksToTrackWithReliabilityAndDebugImages) {
  const fs::path out = test::MakeTempDir("label-cli");
  const auto r = test::RunCli("label --mode intra --masks " + SampleMasks().string() + " --out " +
                              (out / "track.csv").string() + " --debug-dir " + (out / "debug").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("240 labels in 48 frames"), std::string::npos) << r.output;
  std::ifstream in(out / "track.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "frame,label,x,y,intensity,reliability");
  auto track = eval::ReadTrackCsv(out / "track.csv");
  ASSERT_TRUE(track.ok()) << track.status().message();
  ASSERT_EQ(track->frames.size(), 48u);
  // The bundled capsule figures show all five extremities in every frame.
  for (const auto& f : track->frames) {
    for (int k = 0; k < 5; ++k) EXPECT_TRUE(f.present[static_cast<size_t>(k)]) << "frame " << f.frame << " label " << k;
  }
  EXPECT_EQ(test::CountFiles(out / "debug"), 2u * 48u);
  const cv::Mat panel = cv::imread((out / "debug" / "label_00000.png").string());
  ASSERT_FALSE(panel.empty());
  const cv::Mat mask = cv::imread((SampleMasks() / "mask_000.png").string(), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(panel.cols, 2 * mask.cols);
  EXPECT_EQ(panel.rows, mask.rows);
  // Five crucial points and the CoG: six map tiles side by side.
  const cv::Mat maps = cv::imread((out / "debug" / "maps_00000.png").string());
  ASSERT_FALSE(maps.empty());
  EXPECT_EQ(maps.cols % 6, 0);
  EXPECT_GT(maps.cols, 2 * maps.rows);
  fs::remove_all(out);
}

TEST(LabelCli, BadInputsFailClearlyAndWriteNothing) {
  const fs::path dir = test::MakeTempDir("label-cli-bad");
  const fs::path text_file = dir / "text" / "frame_000.png";
  fs::create_directories(text_file.parent_path());
  std::ofstream(text_file) << "not an image";
  const fs::path sizes = dir / "sizes";
  fs::create_directories(sizes);
  cv::imwrite((sizes / "a_0.png").string(), cv::Mat::zeros(20, 30, CV_8UC1));
  cv::imwrite((sizes / "a_1.png").string(), cv::Mat::zeros(21, 30, CV_8UC1));
  const struct {
    const char* name;
    std::string masks;
    std::string expected;
  } runs[] = {
      {"non-image", text_file.parent_path().string(), "frame_000.png': not a readable image file"},
      {"empty glob", "'" + (dir / "*.png").string() + "'", "matches no file"},
      {"missing", (dir / "nope").string(), "nope"},
      {"size change", sizes.string(), "a_1.png': size 30x21 differs"},
  };
  const fs::path out = dir / "out";
  fs::create_directories(out);
  for (const auto& run : runs) {
    const auto r = test::RunCli("label --masks " + run.masks + " --out " + (out / "t.csv").string() + " --debug-dir " +
                                (out / "debug").string() + " -q");
    EXPECT_EQ(r.exit_code, 1) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find(run.expected), std::string::npos) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find("geomocap label: error"), std::string::npos) << run.name;
    EXPECT_FALSE(fs::exists(out / "t.csv")) << run.name << ": partial output left behind";
    fs::remove_all(out / "debug");
  }
  EXPECT_EQ(test::CountFiles(out), 0u);
  fs::remove_all(dir);
}

TEST(LabelCli, BadOptionsAreUsageErrors) {
  EXPECT_EQ(test::RunCli("label --out /tmp/x.csv").exit_code, 2);
  EXPECT_EQ(test::RunCli("label --mode bayes --masks " + SampleMasks().string() + " --out /tmp/x.csv").exit_code, 2);
  const auto unwritable = test::RunCli("label --masks " + SampleMasks().string() + " --out /nonexistent-dir/t.csv");
  EXPECT_EQ(unwritable.exit_code, 1);
  EXPECT_NE(unwritable.output.find("/nonexistent-dir/t.csv"), std::string::npos) << unwritable.output;
}

}  // namespace
}  // namespace geomocap
