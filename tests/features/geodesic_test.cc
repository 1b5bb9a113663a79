// Geodesic distances on shapes whose distances are known by construction, and the
// approximations (morphological, slices) against the exact reference.
#include "geomocap/features/geodesic.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomocap/features/contour.h"
#include "geomocap/synth/stick_figure.h"
#include "support/shapes.h"

namespace geomocap::features {
namespace {

struct Prepared {
  RunSilhouette silhouette;
  SilhouetteContext sctx;
  GeodesicContext gctx;
};

cv::Mat Map(Prepared& p, const cv::Mat& mask, cv::Point seed, GeodesicOptions options) {
  ExtractLargestComponent(mask, &p.sctx, &p.silhouette);
  cv::Mat d;
  ComputeGeodesicMap(p.silhouette, seed, options, &p.gctx, &d);
  return d;
}

GeodesicOptions Exact(GridMetric m) {
  GeodesicOptions o;
  o.method = GeodesicMethod::kExact;
  o.metric = m;
  return o;
}
GeodesicOptions Morph(StructuringElement e, int size) {
  GeodesicOptions o;
  o.method = GeodesicMethod::kMorphological;
  o.element = e;
  o.element_size = size;
  return o;
}
GeodesicOptions Slices() { return GeodesicOptions{}; }

// Largest |approx - exact| over the outer contour (where extraction reads the map), as a
// fraction of the largest exact distance there: the error in units of the body's geodesic
// extent, which is what moves crucial points.
double ContourError(const cv::Mat& mask, const cv::Mat& approx, const cv::Mat& exact) {
  SilhouetteContext sctx;
  RunSilhouette s;
  ExtractLargestComponent(mask, &sctx, &s);
  std::vector<cv::Point> contour;
  TraceOuterContour(mask, s, &contour);
  double worst = 0, range = 0;
  for (const cv::Point& p : contour) {
    const double e = static_cast<double>(exact.at<float>(p));
    range = std::max(range, e);
    worst = std::max(worst, std::abs(static_cast<double>(approx.at<float>(p)) - e));
  }
  return range > 0 ? worst / range : 0;
}

TEST(CentreOfGravity, MatchesImageMoments) {
  std::mt19937 rng(5);
  for (int t = 0; t < 20; ++t) {
    const cv::Mat m = test::RandomBlob(cv::Size(70, 50), rng, 4);
    SilhouetteContext sctx;
    RunSilhouette s;
    ExtractLargestComponent(m, &sctx, &s);
    if (s.empty()) continue;
    cv::Mat kept;
    Rasterize(s, &kept);
    const cv::Moments mo = cv::moments(kept, true);
    const CentreOfGravity c = ComputeCentreOfGravity(s);
    EXPECT_NEAR(c.centroid.x, mo.m10 / mo.m00, 1e-3);
    EXPECT_NEAR(c.centroid.y, mo.m01 / mo.m00, 1e-3);
    EXPECT_TRUE(s.Contains(c.seed.x, c.seed.y));
  }
}

TEST(CentreOfGravity, PulledToNearestInsidePixelWhenOutside) {
  // A ring: the centroid is the hole's centre, outside the silhouette.
  const test::RingInfo ring = test::SquareRing(41, 6);
  SilhouetteContext sctx;
  RunSilhouette s;
  ExtractLargestComponent(ring.mask, &sctx, &s);
  const CentreOfGravity c = ComputeCentreOfGravity(s);
  EXPECT_NEAR(c.centroid.x, 20, 1e-4);
  EXPECT_NEAR(c.centroid.y, 20, 1e-4);
  EXPECT_TRUE(c.pulled_inside);
  ASSERT_TRUE(s.Contains(c.seed.x, c.seed.y));
  // The nearest inside pixels are the hole's edges, distance (41 - 2*2 - 2*6)/2 + 0.5 = 13.
  const double d = std::hypot(c.seed.x - 20.0, c.seed.y - 20.0);
  EXPECT_NEAR(d, 13.0, 1e-9);
}

TEST(GeodesicExact, RectangleGivesCityBlockChessboardAndChamfer) {
  cv::Mat m = cv::Mat::zeros(40, 50, CV_8UC1);
  cv::rectangle(m, cv::Rect(3, 4, 40, 30), 255, cv::FILLED);
  const cv::Point seed(10, 12);
  Prepared p;
  const cv::Mat d4 = Map(p, m, seed, Exact(GridMetric::k4));
  const cv::Mat d8 = Map(p, m, seed, Exact(GridMetric::k8));
  const cv::Mat dc = Map(p, m, seed, Exact(GridMetric::kChamfer34));
  for (int y = 4; y < 34; ++y) {
    for (int x = 3; x < 43; ++x) {
      const int dx = std::abs(x - seed.x), dy = std::abs(y - seed.y);
      ASSERT_EQ(d4.at<float>(y, x), static_cast<float>(dx + dy));
      ASSERT_EQ(d8.at<float>(y, x), static_cast<float>(std::max(dx, dy)));
      // Chamfer 3-4: 3 * straight + 4 * diagonal steps, over 3.
      const float chamfer = static_cast<float>(3 * (std::max(dx, dy) - std::min(dx, dy)) + 4 * std::min(dx, dy)) / 3.f;
      ASSERT_NEAR(dc.at<float>(y, x), chamfer, 1e-4);
      const double euclid = std::hypot(dx, dy);
      if (euclid > 0) {
        ASSERT_LE(std::abs(static_cast<double>(dc.at<float>(y, x)) - euclid) / euclid, 0.061);
      }
    }
  }
  EXPECT_TRUE(std::isinf(d4.at<float>(0, 0)));
}

TEST(GeodesicExact, SpiralDistanceIsPathLength) {
  const test::PathShape spiral = test::Spiral(61, 8);
  ASSERT_GT(spiral.path.size(), 600u);
  Prepared p;
  const cv::Mat d4 = Map(p, spiral.mask, spiral.path.front(), Exact(GridMetric::k4));
  for (size_t i = 0; i < spiral.path.size(); ++i) {
    ASSERT_EQ(d4.at<float>(spiral.path[i]), static_cast<float>(i)) << "path index " << i;
  }
}

TEST(GeodesicExact, LAndCombAreManhattan) {
  Prepared p;
  const test::ShapeWithSeed l = test::LShape(80, 12);
  const cv::Mat dl = Map(p, l.mask, l.seed, Exact(GridMetric::k4));
  const test::CombInfo comb = test::Comb(120, 60, 5, 6, 10);
  const cv::Mat dc = Map(p, comb.mask, comb.seed, Exact(GridMetric::k4));
  for (const auto& [mask, map, seed] : {std::tuple{l.mask, dl, l.seed}, std::tuple{comb.mask, dc, comb.seed}}) {
    for (int y = 0; y < mask.rows; ++y) {
      for (int x = 0; x < mask.cols; ++x) {
        if (mask.at<uint8_t>(y, x) == 0) continue;
        ASSERT_EQ(map.at<float>(y, x), static_cast<float>(std::abs(x - seed.x) + std::abs(y - seed.y)));
      }
    }
  }
}

TEST(GeodesicExact, UAndRingGoAround) {
  Prepared p;
  const test::UShapeInfo u = test::UShape(70, 80, 14, 12);
  const cv::Mat du = Map(p, u.mask, u.seed, Exact(GridMetric::k4));
  for (int y = u.right_arm.y; y < u.right_arm.y + u.right_arm.height; ++y) {
    for (int x = u.right_arm.x; x < u.right_arm.x + u.right_arm.width; ++x) {
      ASSERT_EQ(du.at<float>(y, x), static_cast<float>((u.base_top - u.seed.y) + std::abs(x - u.seed.x) + (u.base_top - y)));
    }
  }
  const test::RingInfo ring = test::SquareRing(50, 8);
  const cv::Mat dr = Map(p, ring.mask, ring.seed, Exact(GridMetric::k4));
  const int right_band_x = ring.hole.x + ring.hole.width;
  for (int y = 0; y < ring.mask.rows; ++y) {
    for (int x = right_band_x; x < ring.mask.cols; ++x) {
      if (ring.mask.at<uint8_t>(y, x) == 0) continue;
      ASSERT_EQ(dr.at<float>(y, x), static_cast<float>(test::RingCityBlock(ring, {x, y}))) << x << "," << y;
    }
  }
}

TEST(GeodesicExact, DiagonalOnlyBridgeStaysFiniteInCityBlock) {
  cv::Mat m = cv::Mat::zeros(10, 10, CV_8UC1);
  cv::rectangle(m, cv::Rect(1, 1, 3, 3), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(4, 4, 3, 3), 255, cv::FILLED);
  Prepared p;
  const cv::Mat d = Map(p, m, cv::Point(1, 1), Exact(GridMetric::k4));
  EXPECT_EQ(d.at<float>(4, 4), 6.f);  // (3,3) at 4, the diagonal step costs 2
  EXPECT_EQ(d.at<float>(6, 6), 10.f);
}

// The morphological method is exact for the elements that match a grid metric.
TEST(GeodesicMorphological, SquareIsChessboardAndCrossIsCityBlock) {
  std::mt19937 rng(11);
  Prepared p;
  for (int t = 0; t < 8; ++t) {
    const test::UShapeInfo u = test::UShape(60 + 5 * t, 70, 10 + t, 9);
    EXPECT_EQ(cv::norm(Map(p, u.mask, u.seed, Morph(StructuringElement::kSquare, 3)),
                       Map(p, u.mask, u.seed, Exact(GridMetric::k8)), cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(Map(p, u.mask, u.seed, Morph(StructuringElement::kCross, 3)),
                       Map(p, u.mask, u.seed, Exact(GridMetric::k4)), cv::NORM_INF), 0);
  }
  // Spiral: iterated dilations follow the corridor, one turn at a time.
  const test::PathShape spiral = test::Spiral(41, 5);
  const cv::Mat dm = Map(p, spiral.mask, spiral.path.front(), Morph(StructuringElement::kCross, 3));
  for (size_t i = 0; i < spiral.path.size(); ++i) ASSERT_EQ(dm.at<float>(spiral.path[i]), static_cast<float>(i));
}

struct ApproximationCase {
  const char* name;
  cv::Mat mask;
  cv::Point seed;
};

std::vector<ApproximationCase> ApproximationCases() {
  std::vector<ApproximationCase> cases;
  const test::ShapeWithSeed l = test::LShape(120, 20);
  cases.push_back({"L", l.mask, l.seed});
  const test::UShapeInfo u = test::UShape(100, 120, 22, 18);
  cases.push_back({"U", u.mask, u.seed});
  const test::PathShape sp = test::Spiral(61, 6);
  cases.push_back({"spiral", sp.mask, sp.path.front()});
  const test::CombInfo comb = test::Comb(160, 90, 6, 8, 14);
  cases.push_back({"comb", comb.mask, comb.seed});
  const test::RingInfo ring = test::SquareRing(90, 16);
  cases.push_back({"hole", ring.mask, ring.seed});
  // A person-like silhouette with slanted limbs, seeded at its centre of gravity.
  synth::StickFigurePose star;
  synth::NamedStickFigurePose("star", &star);
  synth::StickFigureGeometry g;
  g.height_px = 200;
  g.pelvis = {160, 130};
  cv::Mat figure = cv::Mat::zeros(240, 320, CV_8UC1);
  synth::DrawStickFigure(star, g, &figure);
  SilhouetteContext sctx;
  RunSilhouette s;
  ExtractLargestComponent(figure, &sctx, &s);
  cases.push_back({"figure", figure, ComputeCentreOfGravity(s).seed});
  return cases;
}

// Reports and bounds the approximation error of each method on the contour, where it matters.
TEST(GeodesicApproximation, ErrorsAgainstExactOnKnownShapes) {
  Prepared p;
  std::printf("max contour error, %% of the largest geodesic distance\n");
  std::printf("%-8s %17s %17s %17s %19s %17s\n", "shape", "slices vs exact4", "slices vs ch34", "morph sq3 vs ex8",
              "morph oct5 vs ch34", "morph sq9 vs ex8");
  for (const ApproximationCase& c : ApproximationCases()) {
    const cv::Mat e4 = Map(p, c.mask, c.seed, Exact(GridMetric::k4));
    const cv::Mat e8 = Map(p, c.mask, c.seed, Exact(GridMetric::k8));
    const cv::Mat ch = Map(p, c.mask, c.seed, Exact(GridMetric::kChamfer34));
    const cv::Mat sl = Map(p, c.mask, c.seed, Slices());
    const double slices = ContourError(c.mask, sl, e4);
    const double slices_euclid = ContourError(c.mask, sl, ch);
    const double sq3 = ContourError(c.mask, Map(p, c.mask, c.seed, Morph(StructuringElement::kSquare, 3)), e8);
    const double oct5 = ContourError(c.mask, Map(p, c.mask, c.seed, Morph(StructuringElement::kOctagon, 5)), ch);
    const double sq9 = ContourError(c.mask, Map(p, c.mask, c.seed, Morph(StructuringElement::kSquare, 9)), e8);
    std::printf("%-8s %16.1f%% %16.1f%% %16.1f%% %18.1f%% %16.1f%%\n", c.name, 100 * slices, 100 * slices_euclid,
                100 * sq3, 100 * oct5, 100 * sq9);
    EXPECT_LE(slices, 0.03) << c.name;
    // City-block distances overestimate Euclidean ones by up to 41 % along diagonals.
    EXPECT_LE(slices_euclid, 0.45) << c.name;
    EXPECT_EQ(sq3, 0.0) << c.name;
    if (std::string(c.name) == "spiral") {
      // Known by construction: an element wider than the 1-pixel walls reaches across them,
      // so iterated dilations shortcut the corridor. The thesis's trade-off of SE size.
      EXPECT_GT(oct5, 0.5);
      EXPECT_GT(sq9, 0.5);
    } else {
      EXPECT_LE(oct5, 0.15) << c.name;
      // A 9x9 square advances 4 px per dilation: distances are quantised to multiples of 4.
      EXPECT_LE(sq9, 0.10) << c.name;
    }
  }
}

// The slices method measures the length of a real path inside the silhouette, so it never
// underestimates the city-block geodesic distance.
TEST(GeodesicSlices, NeverBelowExactCityBlockOnRandomBlobs) {
  std::mt19937 rng(21);
  Prepared p;
  for (int t = 0; t < 40; ++t) {
    const cv::Mat m = test::RandomBlob(cv::Size(90, 80), rng, 3 + t % 6);
    ExtractLargestComponent(m, &p.sctx, &p.silhouette);
    if (p.silhouette.empty()) continue;
    const cv::Point seed = ComputeCentreOfGravity(p.silhouette).seed;
    cv::Mat e4, sl;
    ComputeGeodesicMap(p.silhouette, seed, Exact(GridMetric::k4), &p.gctx, &e4);
    ComputeGeodesicMap(p.silhouette, seed, Slices(), &p.gctx, &sl);
    for (const features::Run& r : p.silhouette.runs) {
      for (int x = r.x0; x <= r.x1; ++x) {
        ASSERT_GE(sl.at<float>(r.y, x), e4.at<float>(r.y, x)) << "trial " << t << " at " << x << "," << r.y;
        ASSERT_TRUE(std::isfinite(sl.at<float>(r.y, x)));
      }
    }
    EXPECT_EQ(sl.at<float>(seed), 0.f);
  }
}

TEST(GeodesicSlices, PerRunDistancesMatchTheRasterisedMap) {
  const test::UShapeInfo u = test::UShape(80, 90, 16, 12);
  Prepared p;
  const cv::Mat map = Map(p, u.mask, u.seed, Slices());
  const SliceDistances sd = ComputeSliceDistances(p.silhouette, u.seed, &p.gctx);
  for (int y = 0; y < u.mask.rows; ++y) {
    for (int x = 0; x < u.mask.cols; ++x) ASSERT_EQ(sd.At(x, y), map.at<float>(y, x));
  }
}

TEST(GeodesicOptions, RejectsEvenOrTinyElements) {
  GeodesicOptions o = Morph(StructuringElement::kSquare, 4);
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("odd"), std::string::npos);
  o.element_size = 1;
  EXPECT_FALSE(o.IsValid(&why));
  o.element_size = 5;
  EXPECT_TRUE(o.IsValid(&why));
}

}  // namespace
}  // namespace geomocap::features
