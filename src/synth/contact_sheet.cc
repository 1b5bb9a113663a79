#include "geomocap/synth/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

namespace geomocap::synth {

cv::Scalar LabelColour(int k) {
  static const cv::Scalar kColours[] = {
      {0, 220, 255},  // head: yellow
      {0, 0, 255},    // left_hand: red
      {255, 80, 0},   // right_hand: blue
      {0, 200, 0},    // left_foot: green
      {255, 0, 255},  // right_foot: magenta
  };
  return k >= 0 && k < 5 ? kColours[k] : cv::Scalar(255, 255, 255);
}

std::vector<int> KeyFrames(int frame_count, int count) {
  std::vector<int> frames;
  if (frame_count <= 0 || count <= 0) return frames;
  if (count >= frame_count || count == 1) {
    for (int i = 0; i < std::min(count, frame_count); ++i) frames.push_back(i);
    return frames;
  }
  for (int i = 0; i < count; ++i) {
    frames.push_back(static_cast<int>(std::lround(static_cast<double>(i) * (frame_count - 1) / (count - 1))));
  }
  return frames;
}

StatusOr<cv::Mat> MakeContactSheet(std::span<const ContactSheetFrame> frames, const ContactSheetOptions& options) {
  if (frames.empty()) return InvalidArgumentError("contact sheet: no frames");
  if (options.columns < 1) return InvalidArgumentError("contact sheet: columns must be >= 1");
  if (options.thumb_width < 8) return InvalidArgumentError("contact sheet: thumb_width must be >= 8");
  if (options.margin_px < 0 || options.caption_px < 0) {
    return InvalidArgumentError("contact sheet: margin_px and caption_px must be >= 0");
  }
  if (options.mark_radius_px < 1) return InvalidArgumentError("contact sheet: mark_radius_px must be >= 1");
  const cv::Size size = frames[0].image.size();
  for (size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat& image = frames[i].image;
    const std::string which = "contact sheet: frame " + std::to_string(frames[i].frame);
    if (image.empty()) return InvalidArgumentError(which + " is empty");
    if (image.type() != CV_8UC1 && image.type() != CV_8UC3) {
      return InvalidArgumentError(which + " must be CV_8UC1 or CV_8UC3");
    }
    if (image.size() != size) return InvalidArgumentError(which + " has another size than the first frame");
  }
  const int n = static_cast<int>(frames.size());
  const int cols = std::min(options.columns, n);
  const int rows = (n + cols - 1) / cols;
  const int tw = options.thumb_width;
  const int th = std::max(1, static_cast<int>(std::lround(static_cast<double>(tw) * size.height / size.width)));
  const int m = options.margin_px, cap = options.caption_px;
  const double scale = static_cast<double>(tw) / size.width;
  try {
    cv::Mat sheet(rows * (th + cap) + (rows + 1) * m, cols * tw + (cols + 1) * m, CV_8UC3, options.background);
    cv::Mat colour, thumb;
    for (int i = 0; i < n; ++i) {
      const ContactSheetFrame& f = frames[static_cast<size_t>(i)];
      const cv::Point corner(m + (i % cols) * (tw + m), m + (i / cols) * (th + cap + m));
      if (f.image.channels() == 1) {
        cv::cvtColor(f.image, colour, cv::COLOR_GRAY2BGR);
      } else {
        colour = f.image;
      }
      cv::resize(colour, thumb, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
      thumb.copyTo(sheet(cv::Rect(corner, cv::Size(tw, th))));
      cv::Mat cell = sheet(cv::Rect(corner, cv::Size(tw, th)));
      for (const ContactSheetMark& mark : f.marks) {
        const cv::Point p(static_cast<int>(std::lround(mark.position.x * scale)),
                          static_cast<int>(std::lround(mark.position.y * scale)));
        cv::circle(cell, p, options.mark_radius_px, mark.colour, -1, cv::LINE_AA);
      }
      if (cap >= 6) {
        const double font = std::min(0.4, cap / 35.0);
        cv::putText(sheet, std::to_string(f.frame), corner + cv::Point(2, th + cap - 3), cv::FONT_HERSHEY_SIMPLEX,
                    font, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
      }
    }
    return sheet;
  } catch (const cv::Exception& e) {
    return InternalError(std::string("contact sheet: OpenCV failed: ") + e.what());
  }
}

}  // namespace geomocap::synth
