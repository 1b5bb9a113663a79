// Centre of gravity and geodesic distances from it inside the silhouette (thesis 2.3.1-2.3.2).
//
// Crucial points are the contour points that lie geodesically farthest from the body's centre,
// so the distance map is the heart of extraction. Three algorithms sit behind one options
// struct:
//  - kExact: Dijkstra on the pixel grid with a bucket queue (Dial), O(N). The reference.
//  - kMorphological: iterated geodesic dilations with a structuring element (eq 2.5), the
//    thesis's standard, slow, visual method: O(N) per dilation, O(N * L) in all.
//  - kSlices: the thesis's single pass over horizontal runs (2.3.2): each run gets one "key"
//    pixel, the Manhattan-nearest one to its parent's key pixel; distances inside a run grow
//    by the block distance from that key pixel. O(N) to find the runs, then O(R + D) for the
//    run graph and the pass (R runs, D the largest distance): linear in the pixels.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/features/silhouette.h"

namespace geomocap::features {

// Centre of gravity of the silhouette (eq 2.6) and the seed pixel of its distance map.
struct CentreOfGravity {
  cv::Point2f centroid{-1.f, -1.f};  // mean of the pixel coordinates, image pixels
  cv::Point seed{-1, -1};            // the rounded centroid, or the nearest (Euclidean) inside
                                     // pixel when the centroid falls outside the silhouette
  bool pulled_inside = false;        // true when `seed` had to be moved
};

// Precondition: !silhouette.empty().
CentreOfGravity ComputeCentreOfGravity(const RunSilhouette& silhouette);

enum class GeodesicMethod { kSlices, kExact, kMorphological };

// Cost of one grid step for kExact.
enum class GridMetric {
  k4,         // city block: 1 per horizontal/vertical step. A diagonal step costs 2: it is
              // only taken where the silhouette is 8- but not 4-connected, which keeps every
              // pixel of the 8-connected component at a finite distance.
  k8,         // chessboard: 1 per step, diagonals included
  kChamfer34  // 3 per straight step, 4 per diagonal, divided by 3: within 8 % of Euclidean
};

// Structuring element of the morphological method (thesis 2.3.3, Fig. 2.12).
enum class StructuringElement {
  kSquare,   // size x size: one dilation advances the chessboard distance by (size-1)/2
  kOctagon,  // the square with its corners cut (|dx|+|dy| <= r + ceil(r/2)): near isotropic
  kCross     // the diamond |dx|+|dy| <= r: city-block steps, the most anisotropic
};

struct GeodesicOptions {
  GeodesicMethod method = GeodesicMethod::kSlices;
  GridMetric metric = GridMetric::k4;                      // kExact only
  StructuringElement element = StructuringElement::kSquare;  // kMorphological only
  int element_size = 3;                                    // kMorphological only: odd, >= 3

  bool IsValid(std::string* error) const;
};

inline constexpr float kUnreachable = std::numeric_limits<float>::infinity();

// Reusable buffers of the distance computations; they grow to the largest frame seen and are
// reused after that (no allocation per frame once warm).
struct GeodesicContext {
  // kExact
  std::vector<int32_t> cost;                 // bounding box + 1 pixel border, integer costs
  std::vector<std::vector<int32_t>> buckets; // circular bucket queue (Dial)
  // kMorphological
  cv::Mat domain, reached, grown, element;
  // kSlices
  std::vector<int32_t> run_key_x;            // key pixel column of each run, -1 = not reached
  std::vector<int32_t> run_key_distance;     // block distance of the key pixel from the seed
  std::vector<uint8_t> run_settled;
  std::vector<int32_t> run_adjacency_begin;   // run graph, compressed rows
  std::vector<int32_t> run_adjacency;
  int morphological_iterations = 0;          // dilations run by the last kMorphological call
};

// Per-run result of the slices method: distance of pixel (x, y) of run r is
// key_distance[r] + |x - key_x[r]|.
struct SliceDistances {
  const RunSilhouette* silhouette = nullptr;
  const std::vector<int32_t>* key_x = nullptr;
  const std::vector<int32_t>* key_distance = nullptr;

  float At(int x, int y) const;  // kUnreachable outside the silhouette
};

// Runs the slices pass from `seed` (inside the silhouette). Results live in `context`.
SliceDistances ComputeSliceDistances(const RunSilhouette& silhouette, cv::Point seed,
                                     GeodesicContext* context);

// Geodesic distance map of the silhouette from `seed`, in pixels (CV_32FC1 of the image size,
// kUnreachable outside the silhouette). For kMorphological the distance of a pixel reached at
// dilation n is n * (element_size - 1) / 2, so that it is comparable with pixel distances.
// For kSlices the map is the per-run distances rasterised. Preconditions: options valid,
// silhouette not empty, seed inside it.
void ComputeGeodesicMap(const RunSilhouette& silhouette, cv::Point seed, const GeodesicOptions& options,
                        GeodesicContext* context, cv::Mat* distance);

}  // namespace geomocap::features
