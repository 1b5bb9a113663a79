// The hand-off from the skeleton analysis (features) to the intra-image labeller (label):
// plain data, no OpenCV, so that the classification of thesis 2.4.3 is tested on numbers.
#pragma once

#include <cstddef>
#include <vector>

#include "geomocap/core/candidates.h"

namespace geomocap {

// What thesis 2.4.3 measures on one frame's silhouette before classifying its crucial points.
// Every distance is in image pixels; every position is in image pixels (origin top-left, y down).
struct IntraFeatures {
  int frame = -1;                // 0-based index in input order
  ImagePoint centre_of_gravity;  // pulled inside the silhouette (eq 2.6)
  float silhouette_height = 0;   // bounding-box height of the kept component
  float silhouette_bottom = 0;   // y of the lowest silhouette row ("the floor", CoG_down)
  std::vector<Candidate> points; // the crucial points (2-5 after adaptive H, thesis 2.3.3)

  // Geodesic distance along the pruned skeleton between points i and j, row-major n x n
  // (Table 2.2's classification table: row i is Map i). It includes the short link from each
  // point to its skeleton pixel. +inf when unreachable. Empty when there are no points.
  std::vector<float> geodesic;
  // Geodesic distance along the pruned skeleton from the CoG's horizontal projection onto the
  // skeleton to each point (l1, l2 of eq 2.16). +inf when unreachable.
  std::vector<float> from_cog;

  // Torso principal axis (eq 2.12-2.15) of the eroded silhouette: orientation of the axis in
  // radians in image coordinates (x right, y down), defined modulo pi. Meaningful when
  // torso_valid; the labeller draws the line through the CoG with this slope.
  float torso_angle = 0;
  bool torso_valid = false;

  int loops = 0;  // independent loops of the pruned skeleton (= holes of the silhouette), N_l

  int size() const { return static_cast<int>(points.size()); }
  float Geodesic(int i, int j) const {
    return geodesic[static_cast<size_t>(i) * points.size() + static_cast<size_t>(j)];
  }
};

}  // namespace geomocap
