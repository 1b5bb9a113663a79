// 8-connected tracking of the silhouette's outer border (thesis 2.3.3).
//
// An 8-connected contour is thinner at corners than a 4-connected one and each contour pixel
// has exactly two neighbours in the sequence, which is what the 1D analysis of f(p) needs.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/features/silhouette.h"

namespace geomocap::features {

// Traces the outer border of `silhouette` with Moore-neighbour tracing and Jacob's stopping
// criterion. The contour starts at the component's top-most, then left-most pixel and runs
// clockwise as seen on screen (image y down): along the top edge to the right first. A pixel
// on a one-pixel-wide part is visited once on each side. A single-pixel component gives a
// one-element contour; an empty silhouette an empty one. Holes are not traced.
// `mask` is the frame's mask (CV_8UC1, non-zero = person); tracing never leaves the
// 8-connected component it starts in, so other components in the mask do no harm.
void TraceOuterContour(const cv::Mat& mask, const RunSilhouette& silhouette, std::vector<cv::Point>* contour);

}  // namespace geomocap::features
