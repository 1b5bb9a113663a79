#include "geomocap/media/image_sequence.h"

#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "support/test_paths.h"

namespace geomocap::media {
namespace {

namespace fs = std::filesystem;

void WriteMask(const fs::path& p, cv::Size size, uint8_t value = 255) {
  cv::Mat m(size, CV_8UC1, cv::Scalar(0));
  m(cv::Rect(1, 1, 2, 2)).setTo(value);
  ASSERT_TRUE(cv::imwrite(p.string(), m));
}

TEST(NaturalLess, OrdersDigitRunsByValue) {
  EXPECT_TRUE(NaturalLess("f2.png", "f10.png"));
  EXPECT_FALSE(NaturalLess("f10.png", "f2.png"));
  EXPECT_TRUE(NaturalLess("00009.png", "00010.png"));
  EXPECT_TRUE(NaturalLess("a.png", "b.png"));
  EXPECT_FALSE(NaturalLess("same", "same"));
}

TEST(ListImageFiles, DirectoryGlobAndSingleFile) {
  const fs::path dir = test::MakeTempDir("seq");
  for (const char* n : {"m10.png", "m2.png", "m1.png"}) WriteMask(dir / n, {8, 6});
  std::ofstream(dir / "notes.txt") << "not an image";
  auto listed = ListImageFiles(dir.string());
  ASSERT_TRUE(listed.ok()) << listed.status().message();
  ASSERT_EQ(listed->size(), 3u);
  EXPECT_EQ((*listed)[0].filename(), "m1.png");
  EXPECT_EQ((*listed)[2].filename(), "m10.png");
  auto globbed = ListImageFiles((dir / "m1*.png").string());
  ASSERT_TRUE(globbed.ok());
  EXPECT_EQ(globbed->size(), 2u);
  auto single = ListImageFiles((dir / "m2.png").string());
  ASSERT_TRUE(single.ok());
  EXPECT_EQ(single->size(), 1u);
  fs::remove_all(dir);
}

TEST(ListImageFiles, EmptyGlobAndMissingDirectoryAreNamedErrors) {
  const fs::path dir = test::MakeTempDir("seq");
  auto none = ListImageFiles((dir / "*.png").string());
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("matches no file"), std::string::npos);
  auto empty_dir = ListImageFiles(dir.string());
  ASSERT_FALSE(empty_dir.ok());
  EXPECT_NE(empty_dir.status().message().find("holds no image files"), std::string::npos);
  auto missing = ListImageFiles("/nonexistent-geomocap/masks");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent-geomocap/masks"), std::string::npos);
  fs::remove_all(dir);
}

TEST(MaskSequence, ReadsColourAndGreyMasksAsBinary) {
  const fs::path dir = test::MakeTempDir("seq");
  WriteMask(dir / "a.png", {8, 6}, 1);  // value 1 is person too
  cv::Mat colour(6, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  colour.at<cv::Vec3b>(3, 4) = cv::Vec3b(0, 0, 128);
  ASSERT_TRUE(cv::imwrite((dir / "b.png").string(), colour));
  MaskSequence seq({dir / "a.png", dir / "b.png"});
  cv::Mat m;
  ASSERT_TRUE(seq.Read(0, &m).ok());
  EXPECT_EQ(m.type(), CV_8UC1);
  EXPECT_EQ(m.at<uint8_t>(1, 1), 255);
  EXPECT_EQ(cv::countNonZero(m), 4);
  ASSERT_TRUE(seq.Read(1, &m).ok());
  EXPECT_EQ(cv::countNonZero(m), 1);
  EXPECT_EQ(m.at<uint8_t>(3, 4), 255);
  fs::remove_all(dir);
}

TEST(MaskSequence, NonImageAndSizeChangeNameTheFile) {
  const fs::path dir = test::MakeTempDir("seq");
  WriteMask(dir / "a.png", {8, 6});
  WriteMask(dir / "b.png", {9, 6});
  std::ofstream(dir / "c.png") << "this is text, not a PNG";
  MaskSequence seq({dir / "a.png", dir / "b.png", dir / "c.png", dir / "missing.png"});
  cv::Mat m;
  ASSERT_TRUE(seq.Read(0, &m).ok());
  const Status size = seq.Read(1, &m);
  ASSERT_FALSE(size.ok());
  EXPECT_NE(size.message().find("b.png"), std::string::npos);
  EXPECT_NE(size.message().find("9x6 differs from the sequence's 8x6"), std::string::npos) << size.message();
  const Status text = seq.Read(2, &m);
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.message().find("c.png': not a readable image file"), std::string::npos) << text.message();
  EXPECT_FALSE(seq.Read(3, &m).ok());
  fs::remove_all(dir);
}

TEST(WriteImageAtomically, WritesAndFailsCleanly) {
  const fs::path dir = test::MakeTempDir("img");
  const cv::Mat img(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(WriteImageAtomically(dir / "x.png", img).ok());
  EXPECT_FALSE(cv::imread((dir / "x.png").string()).empty());
  const Status bad = WriteImageAtomically(dir / "missing-dir" / "y.png", img);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("y.png"), std::string::npos);
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  EXPECT_EQ(n, 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::media
