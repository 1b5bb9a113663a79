#include "geomocap/synth/noise.h"

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomocap/synth/stick_figure.h"

// Counts calls of the global operator new while `g_count_allocations` is set, to prove that a
// warm ApplyNoise allocates nothing (cv::Mat buffers are checked through their data pointer,
// since OpenCV allocates them with its own allocator).
// GCC inlines these replacements into std::allocator code and then sees free() on memory from
// operator new, which is exactly what they are meant to do.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<int> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace geomocap::synth {
namespace {

struct Figure {
  cv::Mat mask;
  std::vector<cv::Point2d> feet;  // where the soles meet the floor
  double floor_y = 0;
  StickFigureTips tips;
};

Figure StandingFigure() {
  Figure f;
  f.mask = cv::Mat::zeros(240, 320, CV_8UC1);
  StickFigureGeometry geometry;
  geometry.pelvis = {160, 110};
  f.tips = DrawStickFigure(StickFigurePose{}, geometry, &f.mask);
  // The floor line is the first row below the lowest person pixel.
  int bottom = 0;
  for (int y = 0; y < f.mask.rows; ++y)
    if (cv::countNonZero(f.mask.row(y)) > 0) bottom = y;
  f.floor_y = bottom + 1;
  f.feet = {{f.tips.left_foot.x, f.floor_y}, {f.tips.right_foot.x, f.floor_y}};
  return f;
}

int CountDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::compare(a, b, d, cv::CMP_NE);
  return cv::countNonZero(d);
}

// Pixels person in `b` but not in `a`.
cv::Mat Added(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat out;
  cv::bitwise_and(b, ~a, out);
  return out;
}

int Components(const cv::Mat& mask) {
  cv::Mat labels;
  return cv::connectedComponents(mask, labels, 8) - 1;
}

int Holes(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(mask.clone(), contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  int holes = 0;
  for (const cv::Vec4i& h : hierarchy) holes += h[3] >= 0 ? 1 : 0;
  return holes;
}

NoiseOptions AllOn() {
  NoiseOptions o;
  o.shadow.strength = 0.8;
  o.blocks.strength = 0.6;
  o.speckle.strength = 0.5;
  o.fragment.strength = 0.4;
  return o;
}

cv::Mat ForearmRegion(const Figure& f) {
  cv::Mat region = cv::Mat::zeros(f.mask.size(), CV_8UC1);
  cv::line(region, cv::Point(f.tips.left_wrist), cv::Point(f.tips.left_hand), cv::Scalar(255), 9);
  cv::bitwise_and(region, f.mask, region);
  return region;
}

TEST(CastShadow, AddsOnlyBelowTheFloorLineNearTheFeet) {
  const Figure f = StandingFigure();
  ShadowOptions o;
  o.strength = 1;
  cv::Mat noisy = f.mask.clone();
  AddCastShadow(o, f.feet, f.floor_y, 7, &noisy);
  EXPECT_EQ(cv::countNonZero(Added(noisy, f.mask)), 0) << "a shadow never removes pixels";
  const cv::Mat added = Added(f.mask, noisy);
  ASSERT_GT(cv::countNonZero(added), 100);
  const double x_lo = std::min(f.feet[0].x, f.feet[1].x) - o.reach_px * (1 - o.light_side) * (1 + o.jitter) - 1;
  const double x_hi = std::max(f.feet[0].x, f.feet[1].x) + o.reach_px * (1 + o.light_side) * (1 + o.jitter) + 1;
  const double y_hi = f.floor_y + o.depth_px * (1 + o.jitter) + 1;
  std::vector<cv::Point> points;
  cv::findNonZero(added, points);
  for (const cv::Point& p : points) {
    ASSERT_GE(p.y, f.floor_y) << "shadow pixel above the floor line at " << p;
    ASSERT_LE(p.y, y_hi) << p;
    ASSERT_GE(p.x, x_lo) << p;
    ASSERT_LE(p.x, x_hi) << p;
  }
  // Attached to the feet: the silhouette stays one piece.
  EXPECT_EQ(Components(f.mask), 1);
  EXPECT_EQ(Components(noisy), 1);
  // Weaker shadows are smaller.
  o.strength = 0.3;
  cv::Mat weak = f.mask.clone();
  AddCastShadow(o, f.feet, f.floor_y, 7, &weak);
  EXPECT_LT(cv::countNonZero(Added(f.mask, weak)), cv::countNonZero(added));
}

TEST(CastShadow, FeetInTheAirCastNoAttachedShadow) {
  const Figure f = StandingFigure();
  ShadowOptions o;
  o.strength = 1;
  cv::Mat noisy = f.mask.clone();
  const std::vector<cv::Point2d> raised = {{f.feet[0].x, f.floor_y - 20}, {f.feet[1].x, f.floor_y - 30}};
  AddCastShadow(o, raised, f.floor_y, 7, &noisy);
  EXPECT_EQ(CountDiff(noisy, f.mask), 0);
}

TEST(QuantiseBlocks, StrengthOneMakesEveryBlockUniform) {
  const Figure f = StandingFigure();
  for (int block : {4, 8, 5}) {
    BlockOptions o;
    o.strength = 1;
    o.block_size = block;
    cv::Mat noisy = f.mask.clone();
    QuantiseBlocks(o, 3, &noisy);
    EXPECT_GT(CountDiff(noisy, f.mask), 0);
    for (int by = 0; by < noisy.rows; by += block) {
      for (int bx = 0; bx < noisy.cols; bx += block) {
        const cv::Rect r(bx, by, std::min(block, noisy.cols - bx), std::min(block, noisy.rows - by));
        const int person = cv::countNonZero(noisy(r));
        ASSERT_TRUE(person == 0 || person == r.area()) << "block " << r << " of size " << block << " is mixed";
        // The decision follows the fill threshold of the clean block.
        const int clean = cv::countNonZero(f.mask(r));
        ASSERT_EQ(person == r.area(), clean >= o.fill_threshold * r.area()) << r;
      }
    }
  }
}

TEST(QuantiseBlocks, PartialStrengthQuantisesSomeMixedBlocksOnly) {
  const Figure f = StandingFigure();
  BlockOptions o;
  o.strength = 0.5;
  cv::Mat a = f.mask.clone(), b = f.mask.clone();
  QuantiseBlocks(o, 1, &a);
  QuantiseBlocks(o, 2, &b);
  int mixed_left = 0, mixed_clean = 0;
  for (int by = 0; by < a.rows; by += 4) {
    for (int bx = 0; bx < a.cols; bx += 4) {
      const cv::Rect r(bx, by, 4, 4);
      const int clean = cv::countNonZero(f.mask(r));
      if (clean == 0 || clean == 16) {
        ASSERT_EQ(CountDiff(a(r), f.mask(r)), 0) << "uniform block " << r << " changed";
        continue;
      }
      ++mixed_clean;
      const int n = cv::countNonZero(a(r));
      if (n != 0 && n != 16) ++mixed_left;
    }
  }
  ASSERT_GT(mixed_clean, 50);
  EXPECT_GT(mixed_left, mixed_clean / 4);
  EXPECT_LT(mixed_left, 3 * mixed_clean / 4);
  EXPECT_GT(CountDiff(a, b), 0) << "different seeds pick different blocks";
}

TEST(SpeckleAndHoles, AddsComponentsInTheBackgroundAndHolesInTheBody) {
  const Figure f = StandingFigure();
  SpeckleOptions o;
  o.strength = 0.5;
  cv::Mat noisy = f.mask.clone();
  AddSpeckleAndHoles(o, 11, &noisy);
  const int specks = 15, holes = 4;  // round(0.5 * defaults)
  EXPECT_EQ(Components(noisy), Components(f.mask) + specks);
  EXPECT_EQ(Holes(f.mask), 0);
  EXPECT_EQ(Holes(noisy), holes);
  // Specks only where the clean mask is background; holes only where it is person.
  cv::Mat added = Added(f.mask, noisy), removed = Added(noisy, f.mask);
  cv::Mat added_in_body, removed_outside;
  cv::bitwise_and(added, f.mask, added_in_body);
  cv::bitwise_and(removed, ~f.mask, removed_outside);
  EXPECT_EQ(cv::countNonZero(added_in_body), 0);
  EXPECT_EQ(cv::countNonZero(removed_outside), 0);
  EXPECT_GT(cv::countNonZero(removed), 0);
}

TEST(RemoveFragment, RemovesOnlyPixelsOfTheRegion) {
  const Figure f = StandingFigure();
  const cv::Mat region = ForearmRegion(f);
  const int region_px = cv::countNonZero(region);
  ASSERT_GT(region_px, 50);
  FragmentOptions o;
  o.strength = 0.4;
  cv::Mat noisy = f.mask.clone();
  RemoveFragment(o, region, 5, &noisy);
  EXPECT_EQ(cv::countNonZero(Added(f.mask, noisy)), 0) << "a fragment never adds pixels";
  const cv::Mat removed = Added(noisy, f.mask);
  cv::Mat outside;
  cv::bitwise_and(removed, ~region, outside);
  EXPECT_EQ(cv::countNonZero(outside), 0);
  const int removed_px = cv::countNonZero(removed);
  EXPECT_GT(removed_px, 0.2 * region_px);
  EXPECT_LT(removed_px, 0.6 * region_px);
  // The cut splits the limb or shortens it; full strength removes the whole region.
  o.strength = 1;
  cv::Mat all = f.mask.clone();
  RemoveFragment(o, region, 5, &all);
  EXPECT_EQ(cv::countNonZero(Added(all, f.mask)), region_px);
}

TEST(ApplyNoise, StrengthZeroIsIdentity) {
  const Figure f = StandingFigure();
  const cv::Mat region = ForearmRegion(f);
  NoiseScene scene{f.feet, f.floor_y, &region};
  cv::Mat out;
  ASSERT_TRUE(ApplyNoise(f.mask, scene, NoiseOptions{}, 99, 3, &out).ok());
  EXPECT_EQ(CountDiff(out, f.mask), 0);
  // Non-zero input values become 255.
  cv::Mat ones = f.mask / 255;
  ASSERT_TRUE(ApplyNoise(ones, scene, NoiseOptions{}, 99, 3, &out).ok());
  EXPECT_EQ(CountDiff(out, f.mask), 0);
}

TEST(ApplyNoise, DeterministicPerSeedAndFrame) {
  const Figure f = StandingFigure();
  const cv::Mat region = ForearmRegion(f);
  NoiseScene scene{f.feet, f.floor_y, &region};
  const NoiseOptions o = AllOn();
  cv::Mat a, b, c, d;
  ASSERT_TRUE(ApplyNoise(f.mask, scene, o, 42, 7, &a).ok());
  ASSERT_TRUE(ApplyNoise(f.mask, scene, o, 42, 7, &b).ok());
  ASSERT_TRUE(ApplyNoise(f.mask, scene, o, 43, 7, &c).ok());
  ASSERT_TRUE(ApplyNoise(f.mask, scene, o, 42, 8, &d).ok());
  EXPECT_GT(CountDiff(a, f.mask), 0);
  EXPECT_EQ(CountDiff(a, b), 0);
  EXPECT_GT(CountDiff(a, c), 0);
  EXPECT_GT(CountDiff(a, d), 0);
  // In place gives the same result.
  cv::Mat in_place = f.mask.clone();
  ASSERT_TRUE(ApplyNoise(in_place, scene, o, 42, 7, &in_place).ok());
  EXPECT_EQ(CountDiff(in_place, a), 0);
}

TEST(ApplyNoise, EachModelDependsOnTheSeed) {
  const Figure f = StandingFigure();
  const cv::Mat region = ForearmRegion(f);
  NoiseScene scene{f.feet, f.floor_y, &region};
  for (int model = 0; model < 4; ++model) {
    NoiseOptions o;
    (model == 0 ? o.shadow.strength : model == 1 ? o.blocks.strength
     : model == 2                   ? o.speckle.strength
                                    : o.fragment.strength) = 0.5;
    cv::Mat a, b;
    ASSERT_TRUE(ApplyNoise(f.mask, scene, o, 1, 0, &a).ok());
    ASSERT_TRUE(ApplyNoise(f.mask, scene, o, 2, 0, &b).ok());
    EXPECT_GT(CountDiff(a, b), 0) << "model " << model;
  }
}

TEST(ApplyNoise, AllocatesNothingOnceWarm) {
  const Figure f = StandingFigure();
  const cv::Mat region = ForearmRegion(f);
  NoiseScene scene{f.feet, f.floor_y, &region};
  const NoiseOptions o = AllOn();
  cv::Mat out;
  ASSERT_TRUE(ApplyNoise(f.mask, scene, o, 1, 0, &out).ok());
  const uint8_t* buffer = out.data;
  g_allocations = 0;
  g_count_allocations = true;
  bool all_ok = true;
  for (int frame = 1; frame < 20; ++frame) all_ok = ApplyNoise(f.mask, scene, o, 1, frame, &out).ok() && all_ok;
  g_count_allocations = false;
  EXPECT_TRUE(all_ok);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(out.data, buffer);
}

TEST(ApplyNoise, RejectsBadInputsNamingTheField) {
  const Figure f = StandingFigure();
  cv::Mat out;
  NoiseOptions o;
  o.shadow.strength = 1.5;
  Status s = ApplyNoise(f.mask, {}, o, 1, 0, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("shadow.strength"), std::string::npos) << s.message();
  o = {};
  o.blocks.block_size = 0;
  EXPECT_NE(ApplyNoise(f.mask, {}, o, 1, 0, &out).message().find("blocks.block_size"), std::string::npos);
  o = {};
  o.fragment.strength = 0.5;
  const cv::Mat small = cv::Mat::zeros(10, 10, CV_8UC1);
  EXPECT_EQ(ApplyNoise(f.mask, NoiseScene{{}, -1, &small}, o, 1, 0, &out).code(), StatusCode::kInvalidArgument);
  cv::Mat colour(10, 10, CV_8UC3);
  EXPECT_EQ(ApplyNoise(colour, {}, NoiseOptions{}, 1, 0, &out).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ApplyNoise(f.mask, {}, NoiseOptions{}, 1, 0, nullptr).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace geomocap::synth
