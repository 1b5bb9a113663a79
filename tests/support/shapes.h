// Test silhouettes whose geodesic distances or extremities are known by construction.
#pragma once

#include <random>
#include <vector>

#include <opencv2/core.hpp>

namespace geomocap::test {

// A 1-pixel-wide 4-connected square spiral, walked from the outside in. The geodesic city-block
// distance of path[i] from path[0] is exactly i (walls between turns are one pixel wide, so
// no shortcut exists). `turns` full turns in an image of size x size.
struct PathShape {
  cv::Mat mask;
  std::vector<cv::Point> path;
};
PathShape Spiral(int size, int turns);

// An L: a horizontal bar (bottom) and a vertical bar (right), both `width` thick.
// Seed: the left end of the bar, centre row. City-block distance = Manhattan distance (a
// monotone path exists to every pixel).
struct ShapeWithSeed {
  cv::Mat mask;
  cv::Point seed;
};
ShapeWithSeed LShape(int size, int width);

// A U: two vertical arms joined by a base at the bottom. Seed: top of the left arm, centre
// column. `base_top` is the first row of the base; a pixel (x, y) of the right arm above the
// base is at city-block distance (base_top - seed.y) + |x - seed.x| + (base_top - y).
struct UShapeInfo {
  cv::Mat mask;
  cv::Point seed;
  int base_top = 0;
  cv::Rect right_arm;  // the part of the right arm above the base
};
UShapeInfo UShape(int width, int height, int arm_width, int base_height);

// A comb: a horizontal base and `teeth` vertical teeth above it. Seed: left end of the base.
// City-block distance = Manhattan distance. `tips` are the top-centre pixels of the teeth.
struct CombInfo {
  cv::Mat mask;
  cv::Point seed;
  std::vector<cv::Point> tips;
};
CombInfo Comb(int width, int height, int teeth, int tooth_width, int base_height);

// A square band around a square hole. `hole` is the hole rectangle. Seed: middle of the left
// band. City-block distance of a pixel in the right band (x, y) is the shorter way around:
// |x - seed.x| + min(|seed.y - top| + |y - top|, |seed.y - bottom| + |y - bottom|) with top the
// last row above the hole and bottom the first row below it.
struct RingInfo {
  cv::Mat mask;
  cv::Point seed;
  cv::Rect hole;
};
RingInfo SquareRing(int size, int band);
int RingCityBlock(const RingInfo& ring, cv::Point p);

// A palm disc with five fingers (capsules); `tips` are the finger ends.
struct HandInfo {
  cv::Mat mask;
  std::vector<cv::Point2d> tips;
};
HandInfo Hand(int size);

// A random blob (union of random ellipses and capsules), possibly in several pieces.
cv::Mat RandomBlob(cv::Size size, std::mt19937& rng, int parts);

// Random binary noise with the given foreground density.
cv::Mat RandomNoise(cv::Size size, std::mt19937& rng, double density);

}  // namespace geomocap::test
