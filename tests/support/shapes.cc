#include "support/shapes.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace geomocap::test {

PathShape Spiral(int size, int turns) {
  PathShape s;
  s.mask = cv::Mat::zeros(size, size, CV_8UC1);
  // Walk right, down, left, up with shrinking legs; the gap between turns is one pixel.
  cv::Point p(1, 1);
  const cv::Point dirs[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  const int first = size - 3;
  s.path.push_back(p);
  // Leg lengths L, L, L, L-2, L-2, L-4, L-4, ...: each leg stops one wall pixel short of the
  // turn it runs beside.
  for (int t = 0; t < turns * 4; ++t) {
    const int leg = first - 2 * std::max(0, (t - 1) / 2);
    if (leg < 1) break;
    const cv::Point d = dirs[t % 4];
    for (int i = 0; i < leg; ++i) {
      p += d;
      s.path.push_back(p);
    }
  }
  for (const cv::Point& q : s.path) s.mask.at<uint8_t>(q) = 255;
  return s;
}

ShapeWithSeed LShape(int size, int width) {
  ShapeWithSeed s;
  s.mask = cv::Mat::zeros(size, size, CV_8UC1);
  const int m = 2;
  cv::rectangle(s.mask, cv::Rect(m, size - m - width, size - 2 * m, width), 255, cv::FILLED);
  cv::rectangle(s.mask, cv::Rect(size - m - width, m, width, size - 2 * m), 255, cv::FILLED);
  s.seed = cv::Point(m, size - m - width / 2 - 1);
  return s;
}

UShapeInfo UShape(int width, int height, int arm_width, int base_height) {
  UShapeInfo u;
  u.mask = cv::Mat::zeros(height, width, CV_8UC1);
  const int m = 2;
  const cv::Rect left(m, m, arm_width, height - 2 * m);
  const cv::Rect right(width - m - arm_width, m, arm_width, height - 2 * m);
  const cv::Rect base(m, height - m - base_height, width - 2 * m, base_height);
  cv::rectangle(u.mask, left, 255, cv::FILLED);
  cv::rectangle(u.mask, right, 255, cv::FILLED);
  cv::rectangle(u.mask, base, 255, cv::FILLED);
  u.seed = cv::Point(m + arm_width / 2, m);
  u.base_top = base.y;
  u.right_arm = cv::Rect(right.x, right.y, right.width, base.y - right.y);
  return u;
}

CombInfo Comb(int width, int height, int teeth, int tooth_width, int base_height) {
  CombInfo c;
  c.mask = cv::Mat::zeros(height, width, CV_8UC1);
  const int m = 2;
  const cv::Rect base(m, height - m - base_height, width - 2 * m, base_height);
  cv::rectangle(c.mask, base, 255, cv::FILLED);
  const int pitch = (width - 2 * m) / teeth;
  for (int t = 0; t < teeth; ++t) {
    const cv::Rect tooth(m + t * pitch + (pitch - tooth_width) / 2, m, tooth_width, base.y - m);
    cv::rectangle(c.mask, tooth, 255, cv::FILLED);
    c.tips.emplace_back(tooth.x + tooth_width / 2, m);
  }
  c.seed = cv::Point(m, height - m - base_height / 2 - 1);
  return c;
}

RingInfo SquareRing(int size, int band) {
  RingInfo r;
  r.mask = cv::Mat::zeros(size, size, CV_8UC1);
  const int m = 2;
  cv::rectangle(r.mask, cv::Rect(m, m, size - 2 * m, size - 2 * m), 255, cv::FILLED);
  r.hole = cv::Rect(m + band, m + band, size - 2 * m - 2 * band, size - 2 * m - 2 * band);
  cv::rectangle(r.mask, r.hole, 0, cv::FILLED);
  r.seed = cv::Point(m + band / 2, size / 2);
  return r;
}

int RingCityBlock(const RingInfo& ring, cv::Point p) {
  const int top = ring.hole.y - 1;
  const int bottom = ring.hole.y + ring.hole.height;
  const int dx = std::abs(p.x - ring.seed.x);
  const int via_top = std::abs(ring.seed.y - top) + std::abs(p.y - top);
  const int via_bottom = std::abs(ring.seed.y - bottom) + std::abs(p.y - bottom);
  return dx + std::min(via_top, via_bottom);
}

HandInfo Hand(int size) {
  HandInfo h;
  h.mask = cv::Mat::zeros(size, size, CV_8UC1);
  const cv::Point2d palm(size * 0.5, size * 0.62);
  const double palm_r = size * 0.17;
  cv::circle(h.mask, cv::Point(palm), static_cast<int>(palm_r), 255, cv::FILLED);
  // Wrist below the palm.
  cv::rectangle(h.mask, cv::Rect(static_cast<int>(palm.x - palm_r * 0.6), static_cast<int>(palm.y),
                                 static_cast<int>(palm_r * 1.2), static_cast<int>(size * 0.35)),
                255, cv::FILLED);
  const double angles[5] = {-75, -30, -8, 14, 36};  // degrees from up; thumb first
  const double lengths[5] = {0.22, 0.30, 0.33, 0.31, 0.26};
  const double thickness = size * 0.055;
  for (int i = 0; i < 5; ++i) {
    const double a = angles[i] * 3.14159265358979 / 180.0;
    const cv::Point2d dir(std::sin(a), -std::cos(a));
    const cv::Point2d base = palm + dir * (palm_r * 0.7);
    const cv::Point2d end = base + dir * (size * lengths[i]);
    cv::line(h.mask, cv::Point(base), cv::Point(end), 255, static_cast<int>(thickness), cv::LINE_8);
    h.tips.push_back(end + dir * (thickness / 2));
  }
  return h;
}

cv::Mat RandomBlob(cv::Size size, std::mt19937& rng, int parts) {
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  std::uniform_real_distribution<double> ux(0, size.width), uy(0, size.height);
  std::uniform_real_distribution<double> ur(2, std::max(3.0, std::min(size.width, size.height) / 5.0));
  std::uniform_real_distribution<double> ua(0, 180);
  for (int i = 0; i < parts; ++i) {
    const cv::Point c(static_cast<int>(ux(rng)), static_cast<int>(uy(rng)));
    if (i % 2 == 0) {
      cv::ellipse(m, c, cv::Size(static_cast<int>(ur(rng)), static_cast<int>(ur(rng))), ua(rng), 0, 360, 255, cv::FILLED);
    } else {
      const cv::Point d(static_cast<int>(ux(rng)), static_cast<int>(uy(rng)));
      cv::line(m, c, d, 255, std::max(1, static_cast<int>(ur(rng) / 3)));
    }
  }
  return m;
}

cv::Mat RandomNoise(cv::Size size, std::mt19937& rng, double density) {
  cv::Mat m(size, CV_8UC1);
  std::bernoulli_distribution b(density);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) m.at<uint8_t>(y, x) = b(rng) ? 255 : 0;
  }
  return m;
}

}  // namespace geomocap::test
