// Frame sources: a video read on the caller's thread and read ahead on a thread of its own give
// the same frames in the same order (with start / end / step and a crop), the read-ahead source
// reports the end and errors like the direct one, and a variable-frame-rate file is reported.
#include "geomocap/media/frame_source.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "support/test_paths.h"

namespace geomocap::media {
namespace {

namespace fs = std::filesystem;

// Frame i: a grey level of 8 * i and a bar at x = 2 i, so that frames can be told apart after
// lossy coding.
fs::path WriteNumberedVideo(const fs::path& dir, int frames) {
  const fs::path path = dir / "numbered.avi";
  cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(64, 48));
  EXPECT_TRUE(writer.isOpened());
  for (int i = 0; i < frames; ++i) {
    cv::Mat f(48, 64, CV_8UC3, cv::Scalar::all(8 * i));
    cv::rectangle(f, cv::Rect(2 * i, 0, 3, 48), cv::Scalar(255, 255, 255), -1);
    writer.write(f);
  }
  return path;
}

struct Read {
  std::vector<int> indices;
  std::vector<double> means;
  std::vector<cv::Size> sizes;
  std::vector<std::string> warnings;
};

Read ReadAll(const fs::path& path, FrameSourceOptions options) {
  Read r;
  auto opened = FrameSource::Open(path.string(), options);
  EXPECT_TRUE(opened.ok()) << opened.status().message();
  if (!opened.ok()) return r;
  FrameSource& source = **opened;
  cv::Mat f;
  int index = -1;
  for (;;) {
    auto more = source.Next(&f, &index);
    EXPECT_TRUE(more.ok()) << more.status().message();
    if (!more.ok() || !*more) break;
    r.indices.push_back(index);
    r.means.push_back(cv::mean(f)[0]);
    r.sizes.push_back(f.size());
  }
  // The end is sticky.
  auto again = source.Next(&f, &index);
  EXPECT_TRUE(again.ok() && !*again);
  r.warnings = source.warnings();
  return r;
}

TEST(FrameSource, ReadAheadGivesTheSameFramesAsDirectReading) {
  const fs::path dir = test::MakeTempDir("frame_source");
  const fs::path video = WriteNumberedVideo(dir, 30);
  for (int prefetch : {1, 3}) {
    FrameSourceOptions direct, ahead;
    ahead.prefetch = prefetch;
    const Read a = ReadAll(video, direct), b = ReadAll(video, ahead);
    ASSERT_EQ(a.indices.size(), 30u);
    EXPECT_EQ(a.indices, b.indices) << "prefetch " << prefetch;
    EXPECT_EQ(a.means, b.means) << "prefetch " << prefetch;  // same decoder, bit for bit
    // start / end / step and a crop pass through.
    direct.start = ahead.start = 3;
    direct.end = ahead.end = 20;
    direct.step = ahead.step = 4;
    direct.roi = ahead.roi = cv::Rect(4, 2, 40, 30);
    const Read c = ReadAll(video, direct), d = ReadAll(video, ahead);
    EXPECT_EQ(c.indices, (std::vector<int>{3, 7, 11, 15, 19}));
    EXPECT_EQ(c.indices, d.indices);
    EXPECT_EQ(c.means, d.means);
    for (cv::Size s : d.sizes) EXPECT_EQ(s, cv::Size(40, 30));
  }
  fs::remove_all(dir);
}

TEST(FrameSource, KeptFramesAreNotOverwrittenByReadAhead) {
  const fs::path dir = test::MakeTempDir("frame_source_keep");
  const fs::path video = WriteNumberedVideo(dir, 12);
  FrameSourceOptions o;
  o.prefetch = 2;
  auto opened = FrameSource::Open(video.string(), o);
  ASSERT_TRUE(opened.ok());
  std::vector<cv::Mat> kept;  // shallow copies, as a caller that learns a background keeps them
  std::vector<double> means;
  cv::Mat f;
  int index = 0;
  while (*(*opened)->Next(&f, &index)) {
    kept.push_back(f);
    means.push_back(cv::mean(f)[0]);
  }
  ASSERT_EQ(kept.size(), 12u);
  for (size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(cv::mean(kept[i])[0], means[i]) << "frame " << i;
  fs::remove_all(dir);
}

TEST(FrameSource, ReadAheadReportsBadInputLikeDirectReading) {
  const fs::path dir = test::MakeTempDir("frame_source_bad");
  FrameSourceOptions o;
  o.prefetch = 2;
  EXPECT_EQ(FrameSource::Open((dir / "none.mp4").string(), o).status().code(), StatusCode::kNotFound);
  o.prefetch = -1;
  EXPECT_EQ(FrameSource::Open((dir / "none.mp4").string(), o).status().code(), StatusCode::kInvalidArgument);
  // A crop outside the frame: the error names the frame, through the reading thread too.
  const fs::path video = WriteNumberedVideo(dir, 5);
  o.prefetch = 2;
  o.roi = cv::Rect(40, 0, 40, 10);
  auto opened = FrameSource::Open(video.string(), o);
  if (opened.ok()) {
    cv::Mat f;
    int index = 0;
    auto more = (*opened)->Next(&f, &index);
    ASSERT_FALSE(more.ok());
    EXPECT_NE(more.status().message().find("frame 0"), std::string::npos) << more.status().message();
  } else {
    EXPECT_NE(opened.status().message().find("crop"), std::string::npos) << opened.status().message();
  }
  fs::remove_all(dir);
}

TEST(FrameSource, VariableFrameRateIsReportedWithTheFrame) {
  const fs::path vfr = test::SourceDir() / "tests/data/video/vfr.mkv";
  for (int prefetch : {0, 2}) {
    FrameSourceOptions o;
    o.prefetch = prefetch;
    const Read r = ReadAll(vfr, o);
    EXPECT_EQ(r.indices.size(), 15u) << "every frame is kept, in order";
    // The rate changes at frame 9; the container's count (27, its duration at 25 fps) is
    // flagged as an estimate rather than as a truncation.
    ASSERT_EQ(r.warnings.size(), 2u) << "prefetch " << prefetch;
    EXPECT_NE(r.warnings[0].find("frame rate looks variable"), std::string::npos) << r.warnings[0];
    EXPECT_NE(r.warnings[0].find("frame 9"), std::string::npos) << r.warnings[0];
    EXPECT_NE(r.warnings[1].find("unreliable"), std::string::npos) << r.warnings[1];
  }
  // A constant-rate video gives no warning.
  const fs::path dir = test::MakeTempDir("frame_source_cfr");
  EXPECT_TRUE(ReadAll(WriteNumberedVideo(dir, 10), {}).warnings.empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::media
