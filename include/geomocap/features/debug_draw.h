// Debug pictures of crucial-point extraction, laid out like thesis Fig. 2.7: the geodesic map
// as a heat map with the traced contour and the kept maxima, and f(p) / g(p) plotted along the
// contour with the maxima marked.
#pragma once

#include <opencv2/core.hpp>

#include "geomocap/features/extractor.h"

namespace geomocap::features {

// BGR image of the frame's size: distances as a colour map (dark = near the centre of
// gravity, bright = far), background dark grey, contour white, centre of gravity a cross,
// maxima as numbered circles. Needs `candidates.distance` (ExtractionOptions::
// keep_distance_map); without it only the silhouette is shaded.
cv::Mat DrawGeodesicMap(const Candidates& candidates);

// BGR plot of f(p) (grey) and g(p) (black) against the contour index, with a vertical red
// line and the index of each kept maximum, and H in the legend.
cv::Mat DrawFunctionPlot(const Candidates& candidates, cv::Size size);

// The two side by side, at a height of `height` pixels.
cv::Mat DrawDebugPanel(const Candidates& candidates, int height = 360);

}  // namespace geomocap::features
