// `geomocap synth` and `geomocap batch synth|eval` end to end: the researcher's path from a
// manifest to a scored table, and their failure reporting.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_runner.h"
#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;

using test::CountFiles;

TEST(SynthCli, RendersMasksTruthRgbVideoAndPreview) {
  const fs::path out = test::MakeTempDir("synth");
  const auto r = test::RunCli("synth --quiet --motion wave --frames 12 --size 160x120 --view both --noise shadow=0.5,blocks=1 "
                              "--rgb --video --seed 3 --out " + (out / "wave").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* view : {"front", "side"}) {
    const fs::path v = out / "wave" / view;
    EXPECT_EQ(CountFiles(v / "masks"), 12u) << view;
    EXPECT_EQ(CountFiles(v / "clean"), 12u) << view;
    EXPECT_EQ(CountFiles(v / "regions"), 12u) << view;
    EXPECT_EQ(CountFiles(v / "frames"), 12u) << view;
    EXPECT_TRUE(fs::is_regular_file(v / "video.avi")) << view;
    std::ifstream in(v / "truth.json");
    const nlohmann::json truth = nlohmann::json::parse(in);
    EXPECT_EQ(truth["view"], view);
    EXPECT_EQ(truth["frames"].size(), 12u);
    EXPECT_EQ(truth["image_size"][0], 160);
    const cv::Mat frame = cv::imread((v / "frames" / "frame_00005.png").string());
    EXPECT_EQ(frame.type(), CV_8UC3);
  }
  std::ifstream seq(out / "wave" / "sequence.json");
  const nlohmann::json s = nlohmann::json::parse(seq);
  EXPECT_DOUBLE_EQ(s["noise"]["shadow"].get<double>(), 0.5);
  EXPECT_TRUE(fs::is_regular_file(out / "wave" / "preview.png"));
  fs::remove_all(out);
}

TEST(SynthCli, BadOptionsAreNamed) {
  const fs::path out = test::MakeTempDir("synth-bad");
  const std::pair<std::string, std::string> cases[] = {
      {"--motion wave --noise smoke=1", "unknown model 'smoke'"},
      {"--motion wave --noise shadow=3", "strength outside [0, 1]"},
      {"--motion wave --size 100", "--size: '100': expected WxH"},
      {"--motion moonwalk", "motion 'moonwalk': unknown"},
      {"--bvh /nonexistent/clip.bvh --map /nonexistent/map.json", "/nonexistent/clip.bvh"},
      {"--bvh x.bvh", "--bvh needs --map"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = test::RunCli("synth --quiet " + args + " --out " + (out / "s").string());
    EXPECT_EQ(r.exit_code, 1) << args << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out / "s" / "sequence.json")) << args;
  }
  fs::remove_all(out);
}

TEST(SynthCli, DressedPersonCodecsAndTheLookRecorded) {
  const fs::path out = test::MakeTempDir("synth-look");
  const auto r = test::RunCli("synth -q --motion wave --frames 8 --size 160x120 --rgb --video --codec h264 --skin medium "
                              "--wall beige --floor wood --wall-objects 2 --shirt red:checks --trousers grey:plain:wall:0.6 "
                              "--camouflage 0.8 --drift-rate 0.05 --cast-shadow 0.8 --shake 1 --yaw 20 --pitch 10 --out " +
                              (out / "w").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(out / "w" / "front" / "video.mp4"));
  EXPECT_FALSE(fs::exists(out / "w" / "front" / "video.avi"));
  std::ifstream in(out / "w" / "sequence.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["codec"], "h264");
  EXPECT_EQ(s["appearance"]["skin"], "medium");
  EXPECT_EQ(s["appearance"]["trousers"]["colour"], "#8c8c8c");
  EXPECT_EQ(s["appearance"]["trousers"]["camouflage_toward"], "wall");
  EXPECT_DOUBLE_EQ(s["appearance"]["trousers"]["camouflage"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(s["appearance"]["camouflage"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(s["cameras"][0]["yaw_deg"].get<double>(), 20);
  fs::remove_all(out);

  const fs::path bad = test::MakeTempDir("synth-look-bad");
  const std::pair<std::string, std::string> cases[] = {
      {"--skin tan", "--skin requires --rgb"},
      {"--codec mjpg", "--codec requires --video"},
      {"--rgb --video --codec vp9", "--codec"},
      {"--rgb --skin tan --shirt mauve", "--shirt: 'mauve': unknown colour 'mauve'"},
      {"--rgb --skin tan --camouflage 2", "camouflage must be in [0, 1]"},
      {"--rgb --gain-range 1.2", "--gain-range: '1.2': expected MIN,MAX"},
      {"--rgb --shake 30", "shake_px must be in [0, 20]"},
  };
  for (const auto& [args, expected] : cases) {
    const auto e = test::RunCli("synth --quiet --motion wave --frames 4 " + args + " --out " + (bad / "s").string());
    EXPECT_NE(e.exit_code, 0) << args;
    EXPECT_NE(e.output.find(expected), std::string::npos) << args << ": " << e.output;
    EXPECT_FALSE(fs::exists(bad / "s" / "sequence.json")) << args;
  }
  fs::remove_all(bad);
}

TEST(BatchCli, RendersScoresAndReportsOneFailureWithoutStoppingTheRest) {
  const fs::path dir = test::MakeTempDir("batch");
  std::ofstream(dir / "seqs.json") << R"([
    {"name": "jj", "motion": "jumping_jacks", "frames": 16, "size": [160, 120]},
    {"name": "wv", "motion": "wave", "frames": 16, "size": [160, 120], "views": "both"},
    {"name": "missing_clip", "bvh": "does/not/exist.bvh", "map": "nope.json", "size": [160, 120]}
  ])";
  const std::string manifest = (dir / "seqs.json").string();
  const std::string out = (dir / "out").string();
  const auto synth = test::RunCli("batch synth --jobs 2 --manifest " + manifest + " --out " + out);
  EXPECT_EQ(synth.exit_code, 1) << synth.output;  // one sequence failed
  EXPECT_NE(synth.output.find("missing_clip FAILED"), std::string::npos) << synth.output;
  EXPECT_NE(synth.output.find("2 of 3 sequences ok"), std::string::npos) << synth.output;
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "jj" / "sequence.json"));
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "wv" / "side" / "truth.json"));

  const auto eval = test::RunCli("batch eval --manifest " + manifest + " --out " + out + " --summary " +
                                 (dir / "summary.md").string() + " --json " + (dir / "summary.json").string());
  EXPECT_EQ(eval.exit_code, 1) << eval.output;
  EXPECT_NE(eval.output.find("missing_clip FAILED"), std::string::npos) << eval.output;
  EXPECT_NE(eval.output.find("| jj | front | 16 |"), std::string::npos) << eval.output;
  EXPECT_NE(eval.output.find("| wv | side | 16 |"), std::string::npos) << eval.output;
  std::ifstream js(dir / "summary.json");
  const nlohmann::json rows = nlohmann::json::parse(js);
  ASSERT_EQ(rows.size(), 3u);  // jj front, wv front, wv side
  // Jumping jacks seen from the front: every visible extremity sticks out and is reached.
  EXPECT_GE(rows[0]["report"]["overall"]["detected_percent"].get<double>(), 90.0) << rows[0].dump();
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "jj" / "front" / "candidates.csv"));

  // The intra labeller scored the same way, with the thesis's error rates.
  const auto intra = test::RunCli("batch eval --stage intra --manifest " + manifest + " --out " + out + " --json " +
                                  (dir / "intra.json").string());
  EXPECT_EQ(intra.exit_code, 1) << intra.output;
  EXPECT_NE(intra.output.find("missing_clip FAILED"), std::string::npos) << intra.output;
  EXPECT_NE(intra.output.find("| jj | front | 16 |"), std::string::npos) << intra.output;
  EXPECT_NE(intra.output.find("class average"), std::string::npos) << intra.output;
  std::ifstream ij(dir / "intra.json");
  const nlohmann::json intra_rows = nlohmann::json::parse(ij);
  ASSERT_EQ(intra_rows.size(), 3u);

  // And the Bayesian tracker, with each sequence's profile (the default here).
  const auto track = test::RunCli("batch eval --stage track --manifest " + manifest + " --out " + out + " --json " +
                                  (dir / "track.json").string());
  EXPECT_EQ(track.exit_code, 1) << track.output;
  EXPECT_NE(track.output.find("| jj | front | biped_standing | 16 |"), std::string::npos) << track.output;
  std::ifstream tj(dir / "track.json");
  const nlohmann::json track_rows = nlohmann::json::parse(tj);
  ASSERT_EQ(track_rows.size(), 3u);
  EXPECT_LE(track_rows[0]["report"]["average"]["error_rate_percent"].get<double>(), 5.0) << track_rows[0].dump();
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "jj" / "front" / "track_bayes.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap
