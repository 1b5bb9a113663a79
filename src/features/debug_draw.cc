#include "geomocap/features/debug_draw.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

namespace geomocap::features {
namespace {

const cv::Scalar kBackground(40, 40, 40);
const cv::Scalar kMaximumColour(60, 60, 230);  // red in BGR

void DrawLabel(cv::Mat* image, const std::string& text, cv::Point at, double scale, cv::Scalar colour) {
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat DrawGeodesicMap(const Candidates& c) {
  cv::Mat image(c.image_size, CV_8UC3, kBackground);
  if (c.empty()) return image;
  const bool have_map = !c.distance.empty();
  float max_d = 1.f;
  if (have_map) {
    for (const Run& r : c.silhouette.runs) {
      const float* d = c.distance.ptr<float>(r.y);
      for (int x = r.x0; x <= r.x1; ++x) {
        if (std::isfinite(d[x])) max_d = std::max(max_d, d[x]);
      }
    }
  }
  cv::Mat grey(c.image_size, CV_8UC1, cv::Scalar(0));
  for (const Run& r : c.silhouette.runs) {
    uint8_t* out = grey.ptr<uint8_t>(r.y);
    const float* d = have_map ? c.distance.ptr<float>(r.y) : nullptr;
    for (int x = r.x0; x <= r.x1; ++x) {
      const float v = have_map && std::isfinite(d[x]) ? d[x] / max_d : 0.6f;
      out[x] = static_cast<uint8_t>(std::lround(40.f + 215.f * v));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_INFERNO);
  cv::Mat inside;
  cv::compare(grey, 0, inside, cv::CMP_GT);
  colour.copyTo(image, inside);
  for (const cv::Point& p : c.contour) image.at<cv::Vec3b>(p) = cv::Vec3b(255, 255, 255);

  const int marker = std::max(4, c.image_size.height / 60);
  cv::drawMarker(image, c.centre.seed, cv::Scalar(255, 255, 0), cv::MARKER_CROSS, 2 * marker, 2);
  const double scale = std::max(0.35, c.image_size.height / 900.0);
  for (size_t i = 0; i < c.maxima.size(); ++i) {
    const cv::Point p = c.contour[static_cast<size_t>(c.maxima[i].index)];
    cv::circle(image, p, marker, kMaximumColour, 2, cv::LINE_AA);
    DrawLabel(&image, std::to_string(i), p + cv::Point(marker + 2, -marker), scale, cv::Scalar(255, 255, 255));
  }
  return image;
}

cv::Mat DrawFunctionPlot(const Candidates& c, cv::Size size) {
  cv::Mat plot(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 40, right = 10, top = 24, bottom = 24;
  const cv::Rect area(left, top, size.width - left - right, size.height - top - bottom);
  cv::rectangle(plot, area, cv::Scalar(200, 200, 200), 1);
  const size_t n = c.f.size();
  if (n == 0) {
    DrawLabel(&plot, "no silhouette", cv::Point(left + 8, top + 20), 0.5, cv::Scalar(0, 0, 200));
    return plot;
  }
  float hi = 1.f;
  for (float v : c.f) hi = std::max(hi, v);
  auto to_px = [&](size_t i, float v) {
    const double x = area.x + (n > 1 ? static_cast<double>(i) * (area.width - 1) / static_cast<double>(n - 1) : 0.0);
    const double y = area.y + area.height - 1 - static_cast<double>(std::max(0.f, v) / hi) * (area.height - 1);
    return cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  };
  for (const CircularMaximum& m : c.maxima) {
    const cv::Point p = to_px(static_cast<size_t>(m.index), m.value);
    cv::line(plot, cv::Point(p.x, area.y), cv::Point(p.x, area.y + area.height - 1), kMaximumColour, 1);
  }
  auto polyline = [&](const std::vector<float>& values, cv::Scalar colour, int thickness) {
    if (values.size() != n) return;
    std::vector<cv::Point> pts(n);
    for (size_t i = 0; i < n; ++i) pts[i] = to_px(i, values[i]);
    cv::polylines(plot, pts, false, colour, thickness, cv::LINE_AA);
  };
  polyline(c.f, cv::Scalar(170, 170, 170), 1);
  polyline(c.g, cv::Scalar(0, 0, 0), 1);
  for (size_t i = 0; i < c.maxima.size(); ++i) {
    const cv::Point p = to_px(static_cast<size_t>(c.maxima[i].index), c.maxima[i].value);
    DrawLabel(&plot, std::to_string(i), cv::Point(p.x + 3, area.y + 14), 0.45, kMaximumColour);
  }
  char legend[160];
  std::snprintf(legend, sizeof legend, "f(p) grey, g(p) black   H = %.1f px   %zu maxima   %zu contour px",
                static_cast<double>(c.h_used), c.maxima.size(), n);
  cv::putText(plot, legend, cv::Point(left, 16), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  char axis[32];
  std::snprintf(axis, sizeof axis, "%.0f", static_cast<double>(hi));
  cv::putText(plot, axis, cv::Point(2, top + 10), cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(plot, "0", cv::Point(24, area.y + area.height), cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(plot, "contour index p", cv::Point(area.x + area.width / 2 - 50, size.height - 6),
              cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return plot;
}

cv::Mat DrawDebugPanel(const Candidates& c, int height) {
  cv::Mat map = DrawGeodesicMap(c);
  const double s = static_cast<double>(height) / map.rows;
  cv::Mat scaled;
  cv::resize(map, scaled, cv::Size(std::max(1, static_cast<int>(std::lround(map.cols * s))), height), 0, 0,
             s < 1 ? cv::INTER_AREA : cv::INTER_NEAREST);
  const cv::Mat plot = DrawFunctionPlot(c, cv::Size(std::max(480, height * 16 / 9), height));
  cv::Mat panel;
  cv::hconcat(scaled, plot, panel);
  return panel;
}

}  // namespace geomocap::features
