// A contact sheet: key frames of a sequence as a grid of thumbnails (the sequence's
// preview.png, docs/GROUND_TRUTH.md), each with its frame number and optional coloured marks
// (for instance the five extremity tips), so that a rendered sequence can be checked by eye.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"

namespace geomocap::synth {

// A point to mark on a thumbnail.
struct ContactSheetMark {
  cv::Point2d position;     // image pixels of the full-size frame (origin top-left, y down)
  cv::Scalar colour{0, 0, 255};  // BGR
};

struct ContactSheetFrame {
  cv::Mat image;   // CV_8UC1 (a mask) or CV_8UC3 (BGR); every frame of a sheet has the same size
  int frame = 0;   // the number printed under the thumbnail
  std::vector<ContactSheetMark> marks;
};

struct ContactSheetOptions {
  int columns = 4;          // thumbnails per row, >= 1 (fewer when there are fewer frames)
  int thumb_width = 160;    // pixels, >= 8; the height keeps the frames' aspect ratio
  int margin_px = 4;        // pixels between and around thumbnails, >= 0
  int caption_px = 14;      // pixels: height of the frame-number strip under each thumbnail, >= 0
  int mark_radius_px = 3;   // pixels on the sheet, >= 1
  cv::Scalar background{48, 48, 48};  // BGR of the margins and captions
};

// The colour of label k in the order of docs/GROUND_TRUTH.md (head, left_hand, right_hand,
// left_foot, right_foot), BGR; k outside 0..4 gives white.
cv::Scalar LabelColour(int k);

// `count` frame indices spread evenly over [0, frame_count), first and last included
// (fewer when frame_count < count).
std::vector<int> KeyFrames(int frame_count, int count);

// The sheet, CV_8UC3: min(columns, n) thumbnails per row and ceil(n / columns) rows, with
//   width  = cols * thumb_width + (cols + 1) * margin_px,
//   height = rows * (thumb_height + caption_px) + (rows + 1) * margin_px,
// thumb_height = round(thumb_width * frame height / frame width). Frame i sits at row
// i / cols, column i % cols; its thumbnail's top-left corner is
// (margin + col * (thumb_width + margin), margin + row * (thumb_height + caption + margin)).
// Errors: no frames, frames of different sizes or unsupported types, invalid options.
StatusOr<cv::Mat> MakeContactSheet(std::span<const ContactSheetFrame> frames, const ContactSheetOptions& options);

}  // namespace geomocap::synth
