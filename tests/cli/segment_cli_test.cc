// geomocap segment end to end: a rendered RGB video with a cast shadow to masks close to the
// clean ones, every method, the preview and the report; then bad inputs, each named, exit 1.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "cli/cli_runner.h"
#include "geomocap/segment/segmenter.h"
#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;

double MeanIoU(const fs::path& masks, const fs::path& truth, int frames) {
  double sum = 0;
  for (int i = 0; i < frames; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "mask_%05d.png", i);
    const cv::Mat a = cv::imread((masks / name).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat t = cv::imread((truth / name).string(), cv::IMREAD_GRAYSCALE);
    if (a.empty() || t.empty()) return -1;
    sum += segment::MaskIoU(a, t);
  }
  return sum / frames;
}

TEST(SegmentCli, RgbVideoWithAShadowToMasksForEveryMethod) {
  const fs::path dir = test::MakeTempDir("segment-cli");
  const auto synth = test::RunCli("synth -q --motion dodge --frames 20 --size 160x120 --noise shadow=0.8 --rgb --video --out " +
                                  (dir / "seq").string());
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  const fs::path view = dir / "seq" / "front";
  for (const char* method : {"gauss", "wht", "naive", "mog2", "knn"}) {
    const fs::path out = dir / method;
    const auto r = test::RunCli(std::string("segment --method ") + method + " --input " + (view / "video.avi").string() +
                                " --background " + (view / "background.png").string() + " --out " + out.string() +
                                " --report " + (dir / (std::string(method) + ".csv")).string());
    ASSERT_EQ(r.exit_code, 0) << method << ": " << r.output;
    EXPECT_NE(r.output.find("20 frames (video, "), std::string::npos) << r.output;
    const double iou = MeanIoU(out, view / "clean", 20);
    std::printf("%-6s mean IoU against the clean masks %.3f\n", method, iou);
    EXPECT_GT(iou, 0.95) << method;
  }
  // geomocap eval --masks scores them the same way, and finds the visible extremities' tips.
  const auto scored = test::RunCli("eval -q --format json --truth " + view.string() + " --masks " + (dir / "wht").string());
  ASSERT_EQ(scored.exit_code, 0) << scored.output;
  const auto j = nlohmann::json::parse(scored.output);
  EXPECT_EQ(j["frames"], 20);
  EXPECT_NEAR(j["mean_iou"].get<double>(), MeanIoU(dir / "wht", view / "clean", 20), 1e-9);
  EXPECT_GT(j["tips_inside_percent"].get<double>(), 90);
  // Without shadow suppression the shadow joins the feet.
  const auto ns = test::RunCli("segment -q --no-shadow-suppression --input " + (view / "video.avi").string() + " --background " +
                               (view / "background.png").string() + " --out " + (dir / "ns").string());
  ASSERT_EQ(ns.exit_code, 0) << ns.output;
  EXPECT_LT(MeanIoU(dir / "ns", view / "clean", 20), MeanIoU(dir / "wht", view / "clean", 20) - 0.03);
  // The report has a row per frame; a video output and the preview play back with 20 frames.
  std::ifstream report(dir / "wht.csv");
  int rows = -1;
  for (std::string line; std::getline(report, line);) ++rows;
  EXPECT_EQ(rows, 20);
  const auto v = test::RunCli("segment -q --input " + (view / "frames").string() + " --background " + (view / "background.png").string() +
                              " --out " + (dir / "masks.avi").string() + " --preview " + (dir / "preview.avi").string());
  ASSERT_EQ(v.exit_code, 0) << v.output;
  for (const char* name : {"masks.avi", "preview.avi"}) {
    cv::VideoCapture cap((dir / name).string());
    ASSERT_TRUE(cap.isOpened()) << name;
    EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT)), 20) << name;
  }
  // A truncated video: what decodes is segmented, and the user is told where decoding stopped.
  {
    std::ifstream in(view / "video.avi", std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string bytes = buffer.str();
    std::ofstream(dir / "cut.avi", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const auto cut = test::RunCli("segment --input " + (dir / "cut.avi").string() + " --background " + (view / "background.png").string() +
                                " --out " + (dir / "cut").string());
  ASSERT_EQ(cut.exit_code, 0) << cut.output;
  EXPECT_NE(cut.output.find("cut.avi': decoding stopped at frame"), std::string::npos) << cut.output;
  EXPECT_NE(cut.output.find("of the 20 its container announces"), std::string::npos) << cut.output;
  EXPECT_LT(test::CountFiles(dir / "cut"), 20u);
  EXPECT_GT(test::CountFiles(dir / "cut"), 3u);
  // Start, step and a crop.
  const auto part = test::RunCli("segment -q --input " + (view / "frames").string() + " --background " +
                                 (view / "background.png").string() + " --start 4 --step 3 --roi 10,0,140,120 --out " +
                                 (dir / "part").string());
  ASSERT_EQ(part.exit_code, 0) << part.output;
  EXPECT_EQ(test::CountFiles(dir / "part"), 6u);  // 4, 7, 10, 13, 16, 19
  EXPECT_EQ(cv::imread((dir / "part" / "mask_00004.png").string(), cv::IMREAD_GRAYSCALE).cols, 140);
  fs::remove_all(dir);
}

TEST(SegmentCli, BadInputsAreNamed) {
  const fs::path dir = test::MakeTempDir("segment-cli-bad");
  std::ofstream(dir / "broken.avi") << "this is not a video";
  std::ofstream(dir / "empty.mp4");
  cv::imwrite((dir / "small.png").string(), cv::Mat::zeros(10, 10, CV_8UC3));
  fs::create_directories(dir / "frames");
  cv::imwrite((dir / "frames" / "f_0.png").string(), cv::Mat::zeros(40, 50, CV_8UC3));
  cv::imwrite((dir / "frames" / "f_1.png").string(), cv::Mat::zeros(41, 50, CV_8UC3));
  const struct {
    const char* name;
    std::string args;
    std::string expected;
  } runs[] = {
      {"missing", "--input " + (dir / "nope.mp4").string(), "nope.mp4': no such file"},
      {"corrupt video", "--input " + (dir / "broken.avi").string(), "broken.avi'"},
      {"zero-byte video", "--input " + (dir / "empty.mp4").string(), "empty.mp4'"},
      {"size change", "--input " + (dir / "frames").string(), "f_1.png': size 50x41 differs from the first frame's 50x40"},
      {"background size", "--input " + (dir / "frames" / "f_0.png").string() + " --background " + (dir / "small.png").string(),
       "small.png': size 10x10 differs from the input's 50x40"},
      {"crop outside", "--input " + (dir / "frames" / "f_0.png").string() + " --roi 30,0,40,10", "outside the 50x40 frame"},
      {"no camera", "--input 97", "camera 97"},
      {"closing too wide", "--input " + (dir / "frames" / "f_0.png").string() + " --close-radius 30", "cleanup radii must be in [0, 20]"},
      {"negative rate", "--input " + (dir / "frames" / "f_0.png").string() + " --adapt-rate -1", "adapt_rate must be in [0, 1]"},
  };
  for (const auto& run : runs) {
    const auto r = test::RunCli("segment -q " + run.args + " --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 1) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find(run.expected), std::string::npos) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find("geomocap segment: error"), std::string::npos) << run.name << ": " << r.output;
  }
  EXPECT_EQ(test::RunCli("segment --input x --out y --method grabcut").exit_code, 2);
  EXPECT_EQ(test::RunCli("segment --input x --out y --roi 1,2,3").exit_code, 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap
