// Pictures of a capture, like the thesis's figures: the input frame with the silhouette's
// outline, the labelled crucial points and the fitted skeleton drawn over it.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "geomocap/pipeline/capture.h"

namespace geomocap::pipeline {

// How the rig's world (metres, X the subject's left, Y up) lands on the front image: the
// cameras are uncalibrated, so it is fitted each frame, by least squares, to the labelled
// points (u = u0 + s X, v = v0 - s Y), and kept from the last good frame when fewer than two
// labels were placed on the silhouette.
struct OverlayProjection {
  double scale = 0;  // pixels per metre; 0 until fitted
  double u0 = 0, v0 = 0;
};

// The thesis's label colours (BGR): head red, hands green, feet blue.
cv::Scalar LabelColour(int label);

// The labels of one view over `image` (CV_8UC3): filled when tracked, ringed when detected,
// crossed when inferred.
void DrawTrackedLabels(const label::TrackedFrame& labels, cv::Mat* image);

// Draws onto `bgr` (the front frame as decoded, CV_8UC3): the silhouette's outline, the
// labels (filled when tracked, ringed when detected, crossed when inferred; head red, hands
// green, feet blue), the skeleton of `pose` (none: not solved yet) and the frame's flags.
void DrawCaptureOverlay(const CaptureRunner& runner, const PoseFrame* pose, const CaptureFrameQuality& quality,
                        OverlayProjection* projection, cv::Mat* bgr);

}  // namespace geomocap::pipeline
