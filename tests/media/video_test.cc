#include "geomocap/media/video.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "support/test_paths.h"

namespace geomocap::media {
namespace {

namespace fs = std::filesystem;

// A disc moving to the right: frame i differs from every other frame.
cv::Mat MovingDisc(int i) {
  cv::Mat m = cv::Mat::zeros(48, 64, CV_8UC1);
  cv::circle(m, cv::Point(10 + 4 * i, 24), 9, cv::Scalar(255), -1);
  return m;
}

cv::Mat Binarised(const cv::Mat& bgr) {
  cv::Mat grey, mask;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, mask, 127, 255, cv::THRESH_BINARY);
  return mask;
}

int FilesIn(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

Status WriteMasks(const fs::path& path, const VideoWriterOptions& options, int frames, std::string* fourcc) {
  VideoWriter writer;
  GEOMOCAP_RETURN_IF_ERROR(writer.Open(path, {64, 48}, options));
  for (int i = 0; i < frames; ++i) GEOMOCAP_RETURN_IF_ERROR(writer.Write(MovingDisc(i)));
  EXPECT_EQ(writer.frames_written(), frames);
  EXPECT_FALSE(fs::exists(path)) << "nothing under the final name before Close()";
  if (fourcc != nullptr) *fourcc = writer.fourcc();
  return writer.Close();
}

TEST(Video, LosslessRoundTripOfMasks) {
  const fs::path dir = test::MakeTempDir("video");
  for (const char* name : {"masks.avi", "masks.mkv"}) {
    const fs::path path = dir / name;
    std::string fourcc;
    const Status written = WriteMasks(path, {}, 10, &fourcc);
    ASSERT_TRUE(written.ok()) << written.message();
    EXPECT_EQ(fourcc, "FFV1") << name;
    const auto info = ProbeVideo(path);
    ASSERT_TRUE(info.ok()) << info.status().message();
    EXPECT_EQ(info->frame_count, 10) << name;
    EXPECT_EQ(info->size, cv::Size(64, 48)) << name;
    EXPECT_NEAR(info->fps, 30, 1e-6) << name;
    std::vector<cv::Mat> frames;
    ASSERT_TRUE(ReadVideoFrames(path, &frames).ok());
    ASSERT_EQ(frames.size(), 10u);
    for (int i = 0; i < 10; ++i) {
      ASSERT_EQ(frames[static_cast<size_t>(i)].type(), CV_8UC3);
      // FFV1 is lossless: the frames come back exactly, not only after thresholding.
      cv::Mat grey;
      cv::cvtColor(frames[static_cast<size_t>(i)], grey, cv::COLOR_BGR2GRAY);
      EXPECT_EQ(cv::norm(grey, MovingDisc(i), cv::NORM_INF), 0) << name << " frame " << i;
    }
  }
  EXPECT_EQ(FilesIn(dir), 2) << "no temporary files left behind";
  fs::remove_all(dir);
}

TEST(Video, ColourFramesRoundTripLosslessly) {
  const fs::path dir = test::MakeTempDir("video");
  const fs::path path = dir / "rgb.avi";
  cv::Mat frame(48, 64, CV_8UC3);
  cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(256));
  VideoWriter writer;
  ASSERT_TRUE(writer.Open(path, frame.size()).ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(writer.Write(frame).ok());
  ASSERT_TRUE(writer.Close().ok());
  std::vector<cv::Mat> frames;
  ASSERT_TRUE(ReadVideoFrames(path, &frames, 2).ok());
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(cv::norm(frames[1], frame, cv::NORM_INF), 0);
  fs::remove_all(dir);
}

TEST(Video, LossyCodecsKeepFrameCountAndMostOfTheMask) {
  const fs::path dir = test::MakeTempDir("video");
  struct Case { const char* name; VideoCodec codec; };
  for (const Case& c : {Case{"mjpg.avi", VideoCodec::kMjpeg}, Case{"auto.mp4", VideoCodec::kAuto}}) {
    const fs::path path = dir / c.name;
    VideoWriterOptions options;
    options.codec = c.codec;
    std::string fourcc;
    const Status written = WriteMasks(path, options, 10, &fourcc);
    ASSERT_TRUE(written.ok()) << written.message();
    const auto info = ProbeVideo(path);
    ASSERT_TRUE(info.ok()) << info.status().message();
    EXPECT_EQ(info->frame_count, 10) << c.name << " (" << fourcc << ")";
    std::vector<cv::Mat> frames;
    ASSERT_TRUE(ReadVideoFrames(path, &frames).ok());
    ASSERT_EQ(frames.size(), 10u);
    for (int i = 0; i < 10; ++i) {
      cv::Mat diff;
      cv::compare(Binarised(frames[static_cast<size_t>(i)]), MovingDisc(i), diff, cv::CMP_NE);
      EXPECT_LT(cv::countNonZero(diff), 64 * 48 / 100) << c.name << " (" << fourcc << ") frame " << i;
    }
  }
  fs::remove_all(dir);
}

TEST(Video, MjpegQualitySetsTheCompressionAndReadsBackWhole) {
  const fs::path dir = test::MakeTempDir("video");
  cv::RNG rng(3);
  std::vector<cv::Mat> frames(8);
  for (cv::Mat& f : frames) {  // texture at several scales, as a photograph has
    cv::Mat noise(96, 128, CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(200));
    cv::GaussianBlur(noise, f, {0, 0}, 1.5);
    cv::circle(f, {64, 48}, 20, cv::Scalar(30, 60, 200), -1);
  }
  std::uintmax_t size[2] = {0, 0};
  double error[2] = {0, 0};
  const int qualities[2] = {20, 95};
  for (int q = 0; q < 2; ++q) {
    const fs::path path = dir / ("q" + std::to_string(qualities[q]) + ".avi");
    VideoWriter writer;
    VideoWriterOptions o;
    o.codec = VideoCodec::kMjpeg;
    o.quality = qualities[q];
    ASSERT_TRUE(writer.Open(path, {128, 96}, o).ok());
    EXPECT_EQ(writer.fourcc(), "MJPG");
    for (const cv::Mat& f : frames) ASSERT_TRUE(writer.Write(f).ok());
    ASSERT_TRUE(writer.Close().ok());
    size[q] = fs::file_size(path);
    std::vector<cv::Mat> back;
    ASSERT_TRUE(ReadVideoFrames(path, &back).ok());
    ASSERT_EQ(back.size(), frames.size()) << "every frame, through FFmpeg's decoder";
    for (size_t i = 0; i < back.size(); ++i) error[q] += cv::norm(back[i], frames[i], cv::NORM_L1) / static_cast<double>(back[i].total() * 3);
  }
  EXPECT_LT(static_cast<double>(size[0]), 0.7 * static_cast<double>(size[1])) << "quality 20 is much smaller than 95";
  EXPECT_GT(error[0], error[1]) << "and further from the frames";
  // A quality is for MJPG into an .avi only.
  VideoWriter writer;
  VideoWriterOptions o;
  o.quality = 50;
  const Status ffv1 = writer.Open(dir / "x.avi", {128, 96}, o);
  EXPECT_EQ(ffv1.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(ffv1.message().find("quality"), std::string::npos) << ffv1.message();
  o.codec = VideoCodec::kMjpeg;
  EXPECT_FALSE(writer.Open(dir / "x.mp4", {128, 96}, o).ok());
  o.quality = 101;
  EXPECT_FALSE(writer.Open(dir / "x.avi", {128, 96}, o).ok());
  EXPECT_EQ(FilesIn(dir), 2) << "no file for the refused writers";
  fs::remove_all(dir);
}

TEST(Video, BadPathGivesAnErrorNamingItAndNoFile) {
  const fs::path dir = test::MakeTempDir("video");
  const fs::path path = dir / "missing" / "out.avi";
  VideoWriter writer;
  const Status s = writer.Open(path, {64, 48});
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find(path.string()), std::string::npos) << s.message();
  EXPECT_FALSE(writer.is_open());
  EXPECT_EQ(writer.Write(MovingDisc(0)).code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(FilesIn(dir), 0);
  const auto info = ProbeVideo(path);
  EXPECT_EQ(info.status().code(), StatusCode::kNotFound);
  fs::remove_all(dir);
}

TEST(Video, AbandonedOrFailedWritesLeaveNothing) {
  const fs::path dir = test::MakeTempDir("video");
  const fs::path path = dir / "out.avi";
  {
    VideoWriter writer;
    ASSERT_TRUE(writer.Open(path, {64, 48}).ok());
    ASSERT_TRUE(writer.Write(MovingDisc(0)).ok());
    EXPECT_EQ(FilesIn(dir), 1) << "the temporary file exists while writing";
    const Status wrong = writer.Write(cv::Mat::zeros(10, 10, CV_8UC1));
    EXPECT_EQ(wrong.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(wrong.message().find("frame 1"), std::string::npos) << wrong.message();
    EXPECT_NE(wrong.message().find(path.string()), std::string::npos) << wrong.message();
    EXPECT_EQ(writer.Write(cv::Mat::zeros(48, 64, CV_32FC1)).code(), StatusCode::kInvalidArgument);
  }  // destroyed without Close()
  EXPECT_EQ(FilesIn(dir), 0);
  VideoWriterOptions options;
  options.fps = 0;
  VideoWriter writer;
  EXPECT_EQ(writer.Open(path, {64, 48}, options).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(writer.Close().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FilesIn(dir), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::media
