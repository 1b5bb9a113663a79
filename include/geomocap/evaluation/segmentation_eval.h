// Segmentation quality on a synthetic view (docs/GROUND_TRUTH.md): person masks against the
// perfect ones and against the extremities the later stages need.
//
// IoU and boundary F say how much of the silhouette is right; they hardly move when a forearm
// or a lower leg drops out of the mask, which is exactly what ruins labelling (thesis 2.3: the
// crucial points are the silhouette's extremities). So the first number is the share of
// *visible extremity tips inside the mask*: for every frame and label whose extremity truth.json
// marks visible, whether a mask pixel lies within a tolerance of its tip. A mask that loses a
// hand scores 0 for that hand however good its IoU. The 5th-percentile frame IoU tells a
// sequence with a few collapsed frames from a uniformly mediocre one.
//
// Lives in pipeline, not eval, because it reads images (eval stays free of OpenCV).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"
#include "geomocap/eval/ground_truth.h"

namespace geomocap::pipeline {

struct SegmentationEvalOptions {
  double boundary_tolerance_px = 2.0;  // image pixels: boundary F's match distance (segment::BoundaryFScore)
  double tip_tolerance_px = 3.0;       // image pixels: how far the nearest mask pixel may be from a visible tip

  bool IsValid(std::string* error) const;  // both finite and in [0, 100]
};

// True when a non-zero pixel of `mask` (CV_8UC1) has its centre within `tolerance_px`
// (Euclidean) of (x, y), image pixels; a tip outside the image counts the pixels inside it.
bool TipInsideMask(const cv::Mat& mask, double x, double y, double tolerance_px);

struct SegmentationFrameScore {
  int frame = -1;
  double iou = 0;         // segment::MaskIoU against the perfect mask
  double boundary_f = 0;  // segment::BoundaryFScore
  std::array<bool, eval::kNumLabels> visible{};  // truth.json's visibility
  std::array<bool, eval::kNumLabels> inside{};   // visible and TipInsideMask
};

// One frame. Contract: both masks CV_8UC1 of one size (asserted).
SegmentationFrameScore ScoreSegmentationFrame(const cv::Mat& mask, const cv::Mat& perfect, const eval::TruthFrame& truth,
                                              const SegmentationEvalOptions& options);

struct TipShare {
  long visible = 0;             // frames with the extremity visible
  long inside = 0;              // ... and its tip inside the mask
  double inside_percent = -1;   // 100 inside / visible; -1 when never visible
};

struct SegmentationReport {
  std::string masks;  // what was scored, as given
  int frames = 0;
  double mean_iou = 0, p5_iou = 0, min_iou = 0;  // p5: the frame IoU at rank round(0.05 (n - 1))
  double mean_boundary_f = 0;
  std::array<TipShare, eval::kNumLabels> labels;  // order of eval::kLabelNames
  TipShare tips;                                  // every label pooled
  std::vector<SegmentationFrameScore> per_frame;  // in the masks' order
  std::vector<std::string> warnings;              // truth frames without a mask
};

// Scores every mask of `masks` (a folder or glob of mask_NNNNN.png; the number is the frame)
// against `view_dir`'s perfect masks (clean/ when the view has noise models, else masks/) of the
// same file name and its truth.json. Errors name the file: unreadable, another size, a frame
// the truth does not have, no perfect mask, no mask at all.
StatusOr<SegmentationReport> EvaluateSegmentation(const std::filesystem::path& view_dir, const std::string& masks,
                                                  const SegmentationEvalOptions& options);

// The report as a Markdown table (tips inside %, mean IoU, p5 IoU, min IoU, boundary F, then
// the tips per label) or as JSON (the same numbers, per label and per frame; -1 percentages
// as null).
std::string FormatSegmentationMarkdown(const SegmentationReport& report, const SegmentationEvalOptions& options);
std::string FormatSegmentationJson(const SegmentationReport& report, const SegmentationEvalOptions& options);

// The simplest segmenter, as a reference row beside the real ones: a pixel is person when its
// largest channel difference from the plate exceeds `threshold`, then a 3x3 opening removes
// what is thinner than 3 pixels. No lighting compensation, no shadow handling, no adaptation.
struct PlateDifferenceOptions {
  double threshold = 30;  // grey levels, (0, 255)
  bool IsValid(std::string* error) const;
};

// `bgr` and `plate` CV_8UC3 of one size; `mask` CV_8UC1 (reused through create()), 255 = person.
// Errors: type or size mismatches.
Status PlateDifferenceMask(const cv::Mat& bgr, const cv::Mat& plate, const PlateDifferenceOptions& options, cv::Mat* mask);

// The view's video (video.avi, video.mp4 or video.mkv, the first that exists).
StatusOr<std::filesystem::path> ViewVideo(const std::filesystem::path& view_dir);

// Runs PlateDifferenceMask on every frame of `view_dir`'s video against its background.png and
// writes out_dir/mask_NNNNN.png (the folder is created). All or nothing: on an error the masks
// written so far are removed. Returns the frame count.
StatusOr<int> WritePlateDifferenceMasks(const std::filesystem::path& view_dir, const std::filesystem::path& out_dir,
                                        const PlateDifferenceOptions& options);

}  // namespace geomocap::pipeline
