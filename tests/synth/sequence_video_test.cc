// The colour sequence end to end: the dressed person in the frames, the plate, the codecs read
// back by our own reader with every frame, and sequence.json recording the look.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomocap/media/frame_source.h"
#include "geomocap/synth/sequence.h"
#include "support/test_paths.h"

namespace geomocap::synth {
namespace {

namespace fs = std::filesystem;

SequenceOptions ColourSequence(VideoFormat codec) {
  SequenceOptions o;
  o.motion = "jumping_jacks";
  o.camera.image_size = {160, 120};
  o.max_frames = 12;
  o.seed = 4;
  o.rgb = true;
  o.video = true;
  o.codec = codec;
  o.mjpg_quality = 60;
  o.appearance.skin = SkinTone::kTan;
  o.appearance.wall = WallPreset::kBeige;
  o.appearance.wall_objects = 2;
  o.appearance.camouflage = 0.5;
  o.appearance.drift_rate_per_s = 0.1;
  o.appearance.shadow.shape.strength = 0.8;
  o.appearance.shake_px = 1;
  return o;
}

TEST(SequenceVideo, EveryCodecReadsBackWithEveryFrame) {
  const fs::path dir = geomocap::test::MakeTempDir("synth_codecs");
  for (VideoFormat codec : {VideoFormat::kFfv1, VideoFormat::kMjpg, VideoFormat::kH264}) {
    const fs::path out = dir / VideoFormatName(codec);
    ASSERT_TRUE(RenderSequence(ColourSequence(codec), out).ok()) << VideoFormatName(codec);
    const fs::path video = out / "front" / VideoFileName(codec);
    ASSERT_TRUE(fs::is_regular_file(video)) << video;
    auto source = media::FrameSource::Open(video.string());
    ASSERT_TRUE(source.ok()) << source.status().message();
    EXPECT_EQ((*source)->info().size, cv::Size(160, 120));
    cv::Mat frame;
    int index = 0, count = 0;
    double error = 0;
    for (;;) {
      auto more = (*source)->Next(&frame, &index);
      ASSERT_TRUE(more.ok()) << more.status().message();
      if (!*more) break;
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", index);
      const cv::Mat png = cv::imread((out / "front" / "frames" / name).string(), cv::IMREAD_COLOR);
      ASSERT_EQ(png.size(), frame.size());
      error += cv::norm(png, frame, cv::NORM_L1) / static_cast<double>(png.total() * 3);
      ++count;
    }
    EXPECT_EQ(count, 12) << VideoFormatName(codec);
    error /= std::max(1, count);
    if (codec == VideoFormat::kFfv1) {
      EXPECT_EQ(error, 0) << "FFV1 is lossless";
    } else {
      EXPECT_GT(error, 0.2) << VideoFormatName(codec) << " is lossy";
      EXPECT_LT(error, 6) << VideoFormatName(codec) << " stays close to the frames";
    }
    // The plate is lossless whatever the codec, and the look is recorded.
    EXPECT_FALSE(cv::imread((out / "front" / "background.png").string()).empty());
    std::ifstream in(out / "sequence.json");
    const nlohmann::json s = nlohmann::json::parse(in);
    EXPECT_EQ(s["codec"], VideoFormatName(codec));
    EXPECT_EQ(s["video_file"], VideoFileName(codec));
    EXPECT_EQ(s["appearance"]["skin"], "tan");
    EXPECT_DOUBLE_EQ(s["appearance"]["camouflage"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(s["appearance"]["drift"]["rate_per_s"].get<double>(), 0.1);
    EXPECT_DOUBLE_EQ(s["appearance"]["shake_px"].get<double>(), 1.0);
    EXPECT_EQ(s["mjpg_quality"].is_null(), codec != VideoFormat::kMjpg);
  }
  // A lower MJPG quality writes a smaller file.
  SequenceOptions low = ColourSequence(VideoFormat::kMjpg);
  low.mjpg_quality = 10;
  ASSERT_TRUE(RenderSequence(low, dir / "mjpg_low").ok());
  EXPECT_LT(fs::file_size(dir / "mjpg_low/front/video.avi"), fs::file_size(dir / "mjpg/front/video.avi"));
  fs::remove_all(dir);
}

TEST(SequenceVideo, ColourFramesKeepTheTruthAndTheShadowOutOfTheCleanMask) {
  const fs::path dir = geomocap::test::MakeTempDir("synth_colour_truth");
  SequenceOptions o = ColourSequence(VideoFormat::kFfv1);
  o.video = false;
  o.appearance.shake_px = 0;
  o.appearance.drift_rate_per_s = 0;
  o.appearance.drift_amplitude = 0;
  o.appearance.noise_sigma = 0;
  ASSERT_TRUE(RenderSequence(o, dir / "shadow").ok());
  o.appearance.shadow.shape.strength = 0;
  ASSERT_TRUE(RenderSequence(o, dir / "plain").ok());
  long darker = 0;
  for (int k = 0; k < 12; ++k) {
    char f[32], m[32];
    std::snprintf(f, sizeof f, "frame_%05d.png", k);
    std::snprintf(m, sizeof m, "mask_%05d.png", k);
    const cv::Mat a = cv::imread((dir / "plain/front/frames" / f).string()), b = cv::imread((dir / "shadow/front/frames" / f).string());
    const cv::Mat mask = cv::imread((dir / "shadow/front/masks" / m).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat plain_mask = cv::imread((dir / "plain/front/masks" / m).string(), cv::IMREAD_GRAYSCALE);
    EXPECT_EQ(cv::norm(mask, plain_mask, cv::NORM_INF), 0) << "the shadow is not in the masks";
    cv::Mat d;
    cv::absdiff(a, b, d);
    cv::cvtColor(d, d, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::countNonZero((d > 0) & (mask > 0)), 0) << "frame " << k;
    darker += cv::countNonZero(d > 0);
  }
  EXPECT_GT(darker, 100);
  fs::remove_all(dir);
}

TEST(SequenceVideo, CodecOptionsAreChecked) {
  SequenceOptions o = ColourSequence(VideoFormat::kMjpg);
  o.video = false;
  Status s = o.Validate();
  EXPECT_NE(s.message().find("codec: 'mjpg' needs the video output"), std::string::npos) << s.message();
  o.video = true;
  o.mjpg_quality = 101;
  s = o.Validate();
  EXPECT_NE(s.message().find("mjpg_quality"), std::string::npos) << s.message();
  VideoFormat f;
  EXPECT_TRUE(ParseVideoFormat("h264", &f));
  EXPECT_EQ(f, VideoFormat::kH264);
  EXPECT_FALSE(ParseVideoFormat("vp9", &f));
}

}  // namespace
}  // namespace geomocap::synth
