#include "geomocap/synth/render.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace geomocap::synth {
namespace {

// Sub-pixel precision of the OpenCV fill primitives: 4 fractional bits.
constexpr int kShift = 4;
constexpr double kOne = 1 << kShift;

cv::Point Fixed(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * kOne)), static_cast<int>(std::lround(p.y * kOne))};
}

}  // namespace

void ProjectBody(std::span<const Primitive> body, const Camera& camera, std::vector<Primitive2D>* out) {
  out->resize(body.size());
  for (size_t i = 0; i < body.size(); ++i) {
    const Primitive& p = body[i];
    Primitive2D& q = (*out)[i];
    Eigen::Vector2d a, b;
    const bool fa = camera.Project(p.a, &a), fb = camera.Project(p.b, &b);
    q.a = {a.x(), a.y()};
    q.b = {b.x(), b.y()};
    q.radius_a = camera.ProjectRadius(p.radius_a, camera.ToCamera(p.a).z());
    q.radius_b = camera.ProjectRadius(p.radius_b, camera.ToCamera(p.b).z());
    q.part = p.part;
    q.in_front = fa && fb;
  }
}

void DrawPrimitive(const Primitive2D& p, uint8_t value, cv::Mat* image) {
  if (!p.in_front) return;
  // Far outside the image (or non-finite): nothing to draw, and OpenCV's fixed point would overflow.
  const double lim = 1e5;
  if (!(std::abs(p.a.x) < lim && std::abs(p.a.y) < lim && std::abs(p.b.x) < lim && std::abs(p.b.y) < lim &&
        p.radius_a < lim && p.radius_b < lim))
    return;
  const cv::Scalar colour(value);
  const cv::Point2d d = p.b - p.a;
  const double len = std::hypot(d.x, d.y);
  const double ra = std::max(p.radius_a, 0.0), rb = std::max(p.radius_b, 0.0);
  cv::circle(*image, Fixed(p.a), static_cast<int>(std::lround(ra * kOne)), colour, cv::FILLED, cv::LINE_8, kShift);
  if (len <= std::abs(ra - rb) + 1e-9) {  // one disc holds the other
    if (rb > ra) cv::circle(*image, Fixed(p.b), static_cast<int>(std::lround(rb * kOne)), colour, cv::FILLED, cv::LINE_8, kShift);
    return;
  }
  cv::circle(*image, Fixed(p.b), static_cast<int>(std::lround(rb * kOne)), colour, cv::FILLED, cv::LINE_8, kShift);
  // The outer tangents of the two discs: normals n with n.u = (ra - rb) / len.
  const cv::Point2d u = d * (1.0 / len), v(-u.y, u.x);
  const double c = (ra - rb) / len, s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const cv::Point2d n1 = u * c + v * s, n2 = u * c - v * s;
  const cv::Point quad[4] = {Fixed(p.a + n1 * ra), Fixed(p.b + n1 * rb), Fixed(p.b + n2 * rb), Fixed(p.a + n2 * ra)};
  cv::fillConvexPoly(*image, quad, 4, colour, cv::LINE_8, kShift);
}

void RasteriseMask(std::span<const Primitive2D> body, cv::Size size, uint32_t exclude_parts, cv::Mat* mask) {
  mask->create(size, CV_8UC1);
  mask->setTo(cv::Scalar(0));
  for (const Primitive2D& p : body) {
    if (exclude_parts & PartBit(p.part)) continue;
    DrawPrimitive(p, 255, mask);
  }
}

std::array<Eigen::Vector2d, kNumLabels> ProjectedTips(std::span<const Primitive2D> body) {
  std::array<Eigen::Vector2d, kNumLabels> tips;
  for (int k = 0; k < kNumLabels; ++k) {
    const Primitive2D& p = body[static_cast<size_t>(ExtremityPrimitive(static_cast<Label>(k)))];
    const cv::Point2d d = p.b - p.a;
    const double len = std::hypot(d.x, d.y);
    const cv::Point2d tip = len > 1e-6 ? p.b + d * (p.radius_b / len) : p.b;
    tips[static_cast<size_t>(k)] = Eigen::Vector2d(tip.x, tip.y);
  }
  return tips;
}

double DistanceToMask(const cv::Mat& mask, const Eigen::Vector2d& p, double cap) {
  if (mask.empty() || !std::isfinite(p.x()) || !std::isfinite(p.y())) return cap;
  double best2 = cap * cap;
  // Along a row, |x - p.x| never decreases walking away from the column nearest to p (clamped
  // into the image), and so on across rows: the first hit of each walk is its nearest, and a
  // walk ends once it cannot beat the best.
  const int x0 = static_cast<int>(std::lround(std::clamp(p.x(), 0.0, mask.cols - 1.0)));
  const int y0 = static_cast<int>(std::lround(std::clamp(p.y(), 0.0, mask.rows - 1.0)));
  const auto scan_row = [&](int y) {
    const double dy2 = (y - p.y()) * (y - p.y());
    if (dy2 >= best2) return false;
    const uint8_t* row = mask.ptr<uint8_t>(y);
    for (int x = x0; x >= 0; --x) {
      const double d2 = (x - p.x()) * (x - p.x()) + dy2;
      if (d2 >= best2) break;
      if (row[x]) {
        best2 = d2;
        break;
      }
    }
    for (int x = x0 + 1; x < mask.cols; ++x) {
      const double d2 = (x - p.x()) * (x - p.x()) + dy2;
      if (d2 >= best2) break;
      if (row[x]) {
        best2 = d2;
        break;
      }
    }
    return true;
  };
  scan_row(y0);
  for (int y = y0 - 1; y >= 0 && scan_row(y); --y) {
  }
  for (int y = y0 + 1; y < mask.rows && scan_row(y); ++y) {
  }
  return std::sqrt(best2);
}

void ComputeRegionsAndVisibility(std::span<const Primitive2D> body, const cv::Mat& mask, double margin_px,
                                 TruthContext* context, cv::Mat* regions, FrameTruth* truth) {
  const cv::Size size = mask.size();
  regions->create(size, CV_8UC1);
  regions->setTo(cv::Scalar(0));
  context->scratch.create(size, CV_8UC1);
  truth->silhouette_area = cv::countNonZero(mask);
  truth->tips = ProjectedTips(body);
  for (int k = 0; k < kNumLabels; ++k) {
    const Label label = static_cast<Label>(k);
    const uint8_t bit = static_cast<uint8_t>(1u << k);
    context->scratch.setTo(cv::Scalar(0));
    for (const Primitive2D& p : body)
      if (p.part == RegionPart(label)) DrawPrimitive(p, bit, &context->scratch);
    cv::bitwise_or(*regions, context->scratch, *regions);

    // Visibility: region pixels within one extremity radius of the tip, outside the body drawn
    // without the limb; then the tip's distance to that body.
    RasteriseMask(body, size, LimbParts(label), &context->without_limb);
    const Primitive2D& ext = body[static_cast<size_t>(ExtremityPrimitive(label))];
    const Eigen::Vector2d& tip = truth->tips[static_cast<size_t>(k)];
    const double r = std::max(ext.radius_b, 1.0);
    const int x0 = std::max(0, static_cast<int>(std::floor(tip.x() - r)));
    const int x1 = std::min(size.width - 1, static_cast<int>(std::ceil(tip.x() + r)));
    const int y0 = std::max(0, static_cast<int>(std::floor(tip.y() - r)));
    const int y1 = std::min(size.height - 1, static_cast<int>(std::ceil(tip.y() + r)));
    long inside = 0, outside = 0;
    for (int y = y0; y <= y1; ++y) {
      const uint8_t* reg = context->scratch.ptr<uint8_t>(y);
      const uint8_t* rest = context->without_limb.ptr<uint8_t>(y);
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - tip.x(), dy = y - tip.y();
        if (!reg[x] || dx * dx + dy * dy > r * r) continue;
        ++inside;
        if (!rest[x]) ++outside;
      }
    }
    const size_t ku = static_cast<size_t>(k);
    truth->visible_overlap[ku] = inside > 0 && 2 * outside >= inside;
    // Protrusion: how far the tip stands from the rest of the body (capped at the image's
    // diagonal, which a tip in the image never exceeds).
    const double diagonal = std::hypot(static_cast<double>(size.width), static_cast<double>(size.height));
    if (ProtrusionParts(label) != LimbParts(label)) RasteriseMask(body, size, ProtrusionParts(label), &context->without_limb);
    truth->clearance_px[ku] = DistanceToMask(context->without_limb, tip, diagonal);
    truth->visible[ku] = truth->visible_overlap[ku] && truth->clearance_px[ku] >= margin_px;
  }
}

}  // namespace geomocap::synth
