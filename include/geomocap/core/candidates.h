// The hand-off from crucial-point extraction to labelling: plain data, no OpenCV, so that the
// labellers are tested without images (thesis 3.1: "crucial point candidates").
#pragma once

#include <vector>

namespace geomocap {

// A point in image pixels: origin top-left, x right, y down.
struct ImagePoint {
  float x = 0;
  float y = 0;
};

// One local maximum of the filtered geodesic distance function g(p) (thesis 2.3.3, 3.1).
struct Candidate {
  ImagePoint position;     // the contour pixel at the middle of the maximum's flat zone
  float intensity = 0;     // dynamics of the maximum in g: the smaller drop to its two
                           // surrounding minima, in geodesic pixels (thesis 2.3.3)
  int contour_index = -1;  // index of `position` along the traced outer contour
};

// Everything a labeller needs about one frame's silhouette.
struct FrameCandidates {
  int frame = -1;                 // 0-based index in input order
  ImagePoint centre_of_gravity;   // image pixels, pulled inside the silhouette
  float silhouette_height = 0;    // bounding-box height of the kept component, pixels
  std::vector<Candidate> candidates;
};

// What the Bayesian tracker's prior maps are built from (thesis 3.3.1), measured on one frame's
// silhouette (features/torso.h); written beside a candidate dump so that the tracker can run
// from files (io/measures_csv.h).
struct SilhouetteMeasures {
  ImagePoint centre_of_gravity;
  float height = 0;            // bounding-box height h, pixels
  float head_limit_y = 0;      // the head height limit (top after erosion by half the torso element)
  float bottom_y = 0;          // the lowest silhouette row
  float torso_angle = 0;       // radians, image coordinates (x right, y down), modulo pi
  bool torso_valid = false;
};

}  // namespace geomocap
