#include "geomocap/synth/part_image.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <utility>

namespace geomocap::synth {
namespace {

// Toward the light, camera frame (x right, y down, z forward): above, in front and to the left.
constexpr double kLight[3] = {-0.3, -0.5, -0.81};
constexpr double kAmbient = 0.35;
// The hair's lower edge: this share of the head's radius below its centre, along the head axis.
constexpr double kHairLine = 0.15;

// The light a pixel `p` of the projected capsule `q` receives, in [kAmbient, 1].
double Lambert(const Primitive2D& q, const cv::Point2d& p) {
  const cv::Point2d d = q.b - q.a;
  const double len2 = d.dot(d);
  const double t = len2 > 1e-12 ? std::clamp((p - q.a).dot(d) / len2, 0.0, 1.0) : 0.0;
  const cv::Point2d foot = q.a + d * t;
  const double r = std::max(1e-6, q.radius_a + t * (q.radius_b - q.radius_a));
  const cv::Point2d off = p - foot;
  const double dist = std::hypot(off.x, off.y);
  const double rho = std::min(1.0, dist / r);
  const double ux = dist > 1e-9 ? off.x / dist : 0, uy = dist > 1e-9 ? off.y / dist : 0;
  const double nx = ux * rho, ny = uy * rho, nz = -std::sqrt(std::max(0.0, 1 - rho * rho));
  const double norm = std::sqrt(kLight[0] * kLight[0] + kLight[1] * kLight[1] + kLight[2] * kLight[2]);
  const double lambert = std::max(0.0, (nx * kLight[0] + ny * kLight[1] + nz * kLight[2]) / norm);
  return kAmbient + (1 - kAmbient) * lambert;
}

}  // namespace

void RasteriseParts(std::span<const Primitive> body, std::span<const Primitive2D> projected, const Camera& camera,
                    cv::Mat* parts, cv::Mat* shade) {
  assert(body.size() == projected.size() && parts != nullptr);
  parts->create(camera.image_size, CV_8UC1);
  parts->setTo(cv::Scalar(0));
  // BuildBody makes at most kNumBodyParts + 1 primitives (two for the chest); a fixed array keeps
  // the per-frame call free of allocations.
  constexpr size_t kMax = 32;
  std::array<std::pair<double, int>, kMax> order;
  const size_t n = std::min(body.size(), kMax);
  for (size_t i = 0; i < n; ++i) {
    const Primitive& p = body[i];
    const double za = camera.ToCamera(p.a).z() - p.radius_a, zb = camera.ToCamera(p.b).z() - p.radius_b;
    order[i] = {std::min(za, zb), static_cast<int>(i)};
  }
  // Farthest first; ties keep BuildBody's order. An insertion sort: stable, and free of the
  // temporary buffer std::stable_sort may allocate.
  for (size_t i = 1; i < n; ++i) {
    for (size_t j = i; j > 0 && order[j - 1].first < order[j].first; --j) std::swap(order[j - 1], order[j]);
  }
  // The primitive each pixel shows (index + 1), drawn into `shade` when asked for: it is turned
  // into the light in place below.
  if (shade != nullptr) {
    shade->create(camera.image_size, CV_8UC1);
    shade->setTo(cv::Scalar(0));
  }
  const int head = ExtremityPrimitive(Label::kHead);
  for (size_t k = 0; k < n; ++k) {
    const int i = order[k].second;
    const Primitive2D& p = projected[static_cast<size_t>(i)];
    DrawPrimitive(p, static_cast<uint8_t>(static_cast<int>(p.part) + 1), parts);
    if (shade != nullptr) DrawPrimitive(p, static_cast<uint8_t>(i + 1), shade);
  }
  // The hair: the head's pixels above the chord, whichever way the head leans.
  const Primitive2D& h = projected[static_cast<size_t>(head)];
  if (h.in_front) {
    const cv::Point2d axis = h.b - h.a;
    const double len = std::hypot(axis.x, axis.y);
    const cv::Point2d up = len > 1e-12 ? axis * (1 / len) : cv::Point2d(0, -1);
    const double r = h.radius_b;
    const int x0 = std::max(0, static_cast<int>(std::floor(h.b.x - r - 1)));
    const int x1 = std::min(parts->cols - 1, static_cast<int>(std::ceil(h.b.x + r + 1)));
    const int y0 = std::max(0, static_cast<int>(std::floor(h.b.y - r - 1)));
    const int y1 = std::min(parts->rows - 1, static_cast<int>(std::ceil(h.b.y + r + 1)));
    const uint8_t head_value = static_cast<uint8_t>(static_cast<int>(BodyPart::kHead) + 1);
    for (int y = y0; y <= y1; ++y) {
      uint8_t* row = parts->ptr<uint8_t>(y);
      for (int x = x0; x <= x1; ++x) {
        if (row[x] != head_value) continue;
        if ((cv::Point2d(x, y) - h.b).dot(up) > -kHairLine * r) row[x] = kHairPartValue;
      }
    }
  }
  if (shade == nullptr) return;
  for (int y = 0; y < shade->rows; ++y) {
    uint8_t* row = shade->ptr<uint8_t>(y);
    for (int x = 0; x < shade->cols; ++x) {
      if (row[x] == 0) continue;
      const double light = Lambert(projected[static_cast<size_t>(row[x] - 1)], cv::Point2d(x, y));
      row[x] = cv::saturate_cast<uint8_t>(255 * light);
    }
  }
}

}  // namespace geomocap::synth
