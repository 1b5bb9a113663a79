#include "geomocap/features/torso.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace geomocap::features {

bool TorsoOptions::IsValid(std::string* error) const {
  if (!(erosion_fraction >= 0.f && erosion_fraction < 0.5f)) {
    if (error) *error = "torso erosion_fraction must be in [0, 0.5)";
    return false;
  }
  if (!(min_area_fraction >= 0.f && min_area_fraction < 1.f)) {
    if (error) *error = "torso min_area_fraction must be in [0, 1)";
    return false;
  }
  return true;
}

TorsoAxis ComputeTorsoAxis(const cv::Mat& silhouette, cv::Rect box, double height_px, const TorsoOptions& options,
                           TorsoContext* context) {
  TorsoAxis axis;
  box &= cv::Rect(0, 0, silhouette.cols, silhouette.rows);
  if (box.empty()) return axis;
  // Erosion by a disc of radius r = the pixels farther than r from the background: one
  // Euclidean distance transform (O(N)) serves every radius tried.
  const cv::Rect roi(box.x - 1, box.y - 1, box.width + 2, box.height + 2);
  const cv::Rect clipped = roi & cv::Rect(0, 0, silhouette.cols, silhouette.rows);
  cv::distanceTransform(silhouette(clipped), context->distance, cv::DIST_L2, cv::DIST_MASK_5, CV_32F);
  long total = 0;
  for (int y = 0; y < context->distance.rows; ++y) {
    const float* d = context->distance.ptr<float>(y);
    for (int x = 0; x < context->distance.cols; ++x) total += d[x] > 0.f ? 1 : 0;
  }
  double radius = static_cast<double>(options.erosion_fraction) * height_px;
  for (int attempt = 0; attempt < 5; ++attempt) {
    // Moments of the eroded area (eq 2.15), accumulated about the ROI origin.
    double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m02 = 0, m11 = 0;
    const float r = static_cast<float>(radius);
    for (int y = 0; y < context->distance.rows; ++y) {
      const float* d = context->distance.ptr<float>(y);
      for (int x = 0; x < context->distance.cols; ++x) {
        if (!(d[x] > r)) continue;
        const double fx = x, fy = y;
        m00 += 1;
        m10 += fx;
        m01 += fy;
        m20 += fx * fx;
        m02 += fy * fy;
        m11 += fx * fy;
      }
    }
    const bool last = attempt == 4;
    if (m00 >= 3 && (m00 >= static_cast<double>(options.min_area_fraction) * static_cast<double>(total) || last)) {
      const double xb = m10 / m00, yb = m01 / m00;
      const double mu20 = m20 - m00 * xb * xb, mu02 = m02 - m00 * yb * yb, mu11 = m11 - m00 * xb * yb;
      axis.valid = true;
      // eq 2.13 with atan2, so that mu20 == mu02 is defined and the quadrant is right.
      axis.angle_rad = 0.5 * std::atan2(2 * mu11, mu20 - mu02);
      axis.centre = cv::Point2d(xb + clipped.x, yb + clipped.y);
      axis.radius_px = radius;
      axis.area = static_cast<long>(m00);
      return axis;
    }
    // Too little left: a thin or small subject. Halve the radius; the last try is the whole
    // silhouette (radius 0).
    radius = attempt >= 3 ? 0.0 : radius * 0.5;
  }
  return axis;
}

}  // namespace geomocap::features
