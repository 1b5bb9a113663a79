// Robust morphological skeletons (thesis 2.4.1-2.4.2) and the measurements that the intra-image
// labeller needs (2.4.3): geodesic distances between crucial points along the pruned skeleton,
// loops, and the torso axis (features/torso.h).
//
//   kept component -> fill holes below a size (segmentation specks, not body loops)
//     -> homotopic thinning (8-connected foreground, 4-connected background; simple points only,
//        end points kept): one pixel thick, same Euler number as the silhouette (eq 2.9)
//     -> link every crucial point to its geodesically nearest skeleton pixel (breadth-first
//        inside the silhouette, so a hand near the head links to its own arm)
//     -> selective pruning: remove end pixels of branches that do not reach a crucial point, one
//        by one, until idempotence (eq 2.10, Fig. 2.15)
//     -> geodesic skeleton maps: Dijkstra along the pruned skeleton from each crucial point
//        (Fig. 2.17, Table 2.2) and from the CoG's horizontal projection (Fig. 2.19)
//
// The thesis's thinning is "non-optimized" (2.4.1); this one is O(N) per pass and only visits
// the current border, so the whole thinning costs O(area + passes x skeleton length).
#pragma once

#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/intra_features.h"
#include "geomocap/core/status.h"
#include "geomocap/features/extractor.h"
#include "geomocap/features/torso.h"

namespace geomocap::features {

// Buffers of the thinning, reused across frames.
struct ThinningContext {
  std::vector<uint8_t> padded;    // 0/1, the image with one pixel of background around it
  std::vector<int32_t> border;    // indices into `padded` of current border pixels
  std::vector<int32_t> next;
  std::vector<int32_t> candidates;  // of one directional sub-pass
  std::vector<uint8_t> queued;
};

// Homotopic 8-connected thinning of `mask` (CV_8UC1, non-zero = foreground) into `skeleton`
// (CV_8UC1, 255 = skeleton, same size). Peels the border in four directional sub-passes (north,
// south, east, west) so that the result stays medial; a pixel is removed only when it is simple
// (removing it changes no 8-component of the foreground and no 4-component of the background)
// and is not an end point (one neighbour), so branches keep their length. Repeats until a pass
// removes nothing. `mask` and `skeleton` may be the same Mat.
void ThinHomotopic(const cv::Mat& mask, cv::Mat* skeleton, ThinningContext* context);

// Euler number (eq 2.9) of the non-zero pixels of `mask` with 8-connected foreground and
// 4-connected background: components minus holes. Bit-quad count, one pass.
int EulerNumber8(const cv::Mat& mask);

// Skeleton end points: skeleton pixels with exactly one 8-neighbour on the skeleton.
std::vector<cv::Point> SkeletonEndPoints(const cv::Mat& skeleton);

// Selective pruning (thesis 2.4.2, eq 2.10 until idempotence): repeatedly removes end points
// of `skeleton` (CV_8UC1, 255 = skeleton, one pixel thick) that are not in `keep`. A branch
// whose end is in `keep` stays whole; loops have no end and stay. `context` is reused.
void PruneSelectively(std::span<const cv::Point> keep, cv::Mat* skeleton, std::vector<int32_t>* context);

struct SkeletonOptions {
  // Holes of the silhouette smaller than this fraction of (silhouette height)^2 are filled
  // before thinning: a segmentation speck would otherwise add a loop and, through N_l, change
  // the reliability (eq 4.1). 0.002 x 200^2 = 80 px: a hand on the hip makes far larger holes.
  float min_hole_fraction = 0.002f;
  TorsoOptions torso;

  bool IsValid(std::string* error) const;
};

struct SkeletonTimings {
  double thinning_ms = 0;  // hole filling + thinning
  double pruning_ms = 0;   // links + selective pruning
  double maps_ms = 0;      // geodesic skeleton maps
  double torso_ms = 0;
  double total_ms = 0;
};

// Everything the analysis computed on one frame, for debug images and tests. Reused.
struct SkeletonResult {
  cv::Mat silhouette;               // CV_8UC1 kept component, holes below the size filled
  cv::Mat raw;                      // CV_8UC1, 255 = skeleton after thinning
  cv::Mat pruned;                   // CV_8UC1, 255 = skeleton after selective pruning
  std::vector<cv::Point> anchors;   // per crucial point, its skeleton pixel ({-1,-1}: none)
  std::vector<float> link_px;       // per crucial point, geodesic pixels to its anchor
  cv::Point cog_projection{-1, -1}; // skeleton pixel on (or nearest to) the CoG's row
  int euler = 0;                    // Euler number of `silhouette` (= that of `raw`, `pruned`)
  int filled_holes = 0;             // holes filled before thinning
  TorsoAxis torso;
  SkeletonTimings timings;
};

// Runs the analysis on the extractor's output. Owns its buffers; reuse one per thread.
class SkeletonAnalyzer {
 public:
  explicit SkeletonAnalyzer(const SkeletonOptions& options);
  Status Validate() const;

  // `candidates` is an Extractor::Run output; its maxima are the crucial points. When more than
  // `max_points` maxima are present, the strongest `max_points` are kept (defined output for
  // the labeller, which handles 2-5). An empty silhouette gives an `out` with no points.
  void Run(const Candidates& candidates, int frame, SkeletonResult* result, IntraFeatures* out,
           int max_points = 5);

 private:
  void FillSmallHoles(const Candidates& c, SkeletonResult* r);
  void Link(SkeletonResult* r);
  void Dijkstra(const cv::Mat& skeleton, cv::Point source, std::vector<float>* distance);

  SkeletonOptions options_;
  ThinningContext thinning_;
  TorsoContext torso_;
  std::vector<int32_t> queue_;
  std::vector<int32_t> labels_;   // hole labels, bounding-box sized
  std::vector<int32_t> steps_;    // link search, image sized, -1 between searches
  std::vector<float> dist_;
  std::vector<float> map_;
  std::vector<std::pair<float, int32_t>> heap_;
  std::vector<cv::Point> points_;
  std::vector<cv::Point> keep_;  // anchors in ROI coordinates, for the pruning
};

// Debug panel like thesis Fig. 2.16: the silhouette in grey with the raw skeleton (left) and the
// pruned skeleton with the torso axis (right); `marks` are drawn as discs on both halves.
struct DebugMark {
  ImagePoint position;
  cv::Scalar colour;  // BGR
};
cv::Mat DrawSkeletonPanel(const SkeletonResult& result, std::span<const DebugMark> marks, ImagePoint cog);

// The geodesic skeleton maps (thesis Fig. 2.17, Table 2.2): one tile per crucial point of
// `features`, then one for the CoG's projection (Fig. 2.19), each the pruned skeleton coloured by
// distance from its source with the other points' distances written beside them.
cv::Mat DrawSkeletonMaps(const SkeletonResult& result, const IntraFeatures& features);

}  // namespace geomocap::features
