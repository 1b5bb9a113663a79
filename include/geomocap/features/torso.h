// The torso's principal axis (thesis 2.4.3, eq 2.12-2.15): the silhouette is eroded by a disc
// so that the limbs vanish and mostly the torso remains ([Ohya et al. 2002]); the axis is the
// least-squares line through what is left, from its central moments.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace geomocap::features {

struct TorsoOptions {
  // Erosion disc radius as a fraction of the silhouette's bounding-box height. It must exceed a
  // limb's radius (arms ~0.025-0.03, legs ~0.035-0.045 of the height) and stay below the
  // torso's half width (~0.075-0.1): 0.055 keeps the torso (and often the head, which lies on
  // the same axis) and drops the limbs. The thesis leaves it as an initial parameter.
  float erosion_fraction = 0.055f;
  // When less than this fraction of the silhouette area survives, the radius is halved (up to
  // three times), then the whole silhouette is used: thin or small subjects keep an axis.
  float min_area_fraction = 0.02f;
  // Largest side of the square cells the erosion is computed on: 1 = every pixel (exact, the
  // intra route's default); 4 = up to a 16 times smaller grid, what the Bayesian tracker's prior
  // maps use, since their Gaussians are far wider than a cell (bench/track_bench,
  // docs/PERFORMANCE.md). The cell used never exceeds the erosion radius / 2.5, so small
  // subjects keep full resolution.
  int cell_px = 1;

  bool IsValid(std::string* error) const;
};

struct TorsoAxis {
  bool valid = false;
  double angle_rad = 0;        // eq 2.13: orientation in image coordinates (x right, y down), mod pi
  cv::Point2d centre{-1, -1};  // eq 2.14 (alpha, beta): centroid of the eroded area, pixels
  double radius_px = 0;        // erosion radius actually used (0: the whole silhouette)
  long area = 0;               // pixels left after erosion
  // Thesis 3.3.1: highest row left after an erosion by half the nominal radius (-1: none), and
  // the head height limit, that row moved back up by the half radius (never above the box).
  int eroded_top_y = -1;
  double head_limit_y = -1;
};

// Buffers reused across frames: once they have grown to the largest silhouette seen, the axis
// allocates nothing.
struct TorsoContext {
  std::vector<float> squared;  // squared Euclidean distance to the background, bounding-box ROI
  std::vector<float> line;     // one row or column of the 1D transform
  std::vector<float> envelope_z;
  std::vector<int> envelope_v;
  std::vector<uint8_t> coarse;  // the cell grid when cell_px > 1
  std::vector<int> counts;      // foreground pixels per cell of one grid row
};

// `silhouette` is CV_8UC1, non-zero = person; `height_px` its bounding-box height.
TorsoAxis ComputeTorsoAxis(const cv::Mat& silhouette, cv::Rect bounding_box, double height_px,
                           const TorsoOptions& options, TorsoContext* context);

}  // namespace geomocap::features
