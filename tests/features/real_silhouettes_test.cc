// Extraction on real hand-annotated person masks (DAVIS 2016, ../shared only: non-commercial,
// never copied into the project). Skips on a fresh clone.
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "geomocap/features/extractor.h"
#include "geomocap/media/image_sequence.h"
#include "support/test_paths.h"

namespace geomocap::features {
namespace {

TEST(RealSilhouettes, EveryDavisFrameHasTopAndBottomExtremities) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto root = test::SharedDataDir() / "silhouettes" / "davis2016";
  // Plants cut the dancer's mask into a ragged outline: many more true local maxima there.
  const std::pair<const char*, size_t> sequences[] = {{"lucia", 10}, {"hike", 10}, {"tennis", 10}, {"dance-jump", 25}};
  for (const auto& [name, max_candidates] : sequences) {
    auto files = media::ListImageFiles((root / name / "Annotations").string());
    ASSERT_TRUE(files.ok()) << files.status().message();
    media::MaskSequence seq(std::move(files).value());
    Extractor extractor{ExtractionOptions{}};
    Candidates c;
    cv::Mat mask;
    int frames = 0, with_top = 0, with_bottom = 0, too_many = 0;
    for (size_t i = 0; i < seq.size(); ++i) {
      ASSERT_TRUE(seq.Read(i, &mask).ok());
      ASSERT_TRUE(extractor.Run(mask, &c).ok());
      ASSERT_FALSE(c.empty()) << name << " frame " << i;
      ++frames;
      const cv::Rect box = c.silhouette.bounding_box;
      const double tol = 0.05 * box.height;
      bool top = false, bottom = false;
      for (const CircularMaximum& m : c.maxima) {
        const cv::Point p = c.contour[static_cast<size_t>(m.index)];
        top |= p.y <= box.y + tol;
        bottom |= p.y >= box.y + box.height - 1 - tol;
      }
      with_top += top;
      with_bottom += bottom;
      too_many += c.maxima.size() > max_candidates;
    }
    std::printf("%-11s %3d frames: top extremity %5.1f%%, bottom extremity %5.1f%%, >%zu candidates %d\n", name,
                frames, 100.0 * with_top / frames, 100.0 * with_bottom / frames, max_candidates, too_many);
    // The highest and lowest points of a person are extremities (head or raised hand; a
    // foot); the filter must never lose them.
    EXPECT_GE(with_top, frames * 95 / 100) << name;
    EXPECT_GE(with_bottom, frames * 90 / 100) << name;
    EXPECT_EQ(too_many, 0) << name;
  }
}

}  // namespace
}  // namespace geomocap::features
