// Crucial-point extraction: from a binary silhouette to candidate extremities with
// intensities (thesis 2.3 and 3.1).
//
//   mask -> largest 8-connected component (runs) -> centre of gravity (eq 2.6, pulled inside)
//        -> geodesic distances from it (2.3.1-2.3.2) -> outer contour (8-connected)
//        -> f(p) = distance along the contour -> g = H-maxima filter (eq 2.7)
//        -> maxima of g at flat-zone middles, intensity = dynamics.
//
// The extractor owns every buffer it needs and reuses them from frame to frame: after the
// first frames of a sequence, Run() performs no allocation (std::vector and cv::Mat keep
// their capacity).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/features/contour.h"
#include "geomocap/features/geodesic.h"
#include "geomocap/features/hmaxima.h"
#include "geomocap/features/silhouette.h"

namespace geomocap::features {

enum class ExtractionMode {
  kCandidates,  // fixed H, every maximum of g with its intensity: input of the Bayesian
                // tracker (thesis 3.1)
  kIntra        // adaptive H: while more than `intra_max_points` maxima remain, raise H and
                // recompute (thesis 2.3.3), for the intra-image labeller
};

struct ExtractionOptions {
  ExtractionMode mode = ExtractionMode::kCandidates;
  GeodesicOptions geodesic;
  // H in geodesic pixels. When <= 0, H = h_fraction * the kept silhouette's bounding-box
  // height, so that one setting works at every image size and subject distance.
  float h_pixels = 0.f;
  // 0.05 of the height keeps head, hands and feet of a clean silhouette and removes shoulder
  // bumps and border noise of a few pixels (docs/REAL_SILHOUETTES.md shows the trade-off on
  // real masks: 4.5-6.3 candidates per frame on average at 0.05, 6.3-7.1 at 0.03).
  float h_fraction = 0.05f;
  int intra_max_points = 5;        // thesis 2.3.3: at most five extremities
  float intra_h_growth = 1.25f;    // each retry multiplies H by this (and adds at least 1 px)
  int intra_max_retries = 64;      // bounds the loop on pathological shapes
  bool keep_distance_map = false;  // fill Candidates::distance (debug images); costs O(N)

  bool IsValid(std::string* error) const;
};

// Milliseconds spent in each step of the last Run().
struct ExtractionTimings {
  double components_ms = 0;
  double centre_ms = 0;
  double geodesic_ms = 0;
  double contour_ms = 0;
  double function_ms = 0;  // sampling f(p) along the contour
  double hmaxima_ms = 0;   // all H iterations together
  double total_ms = 0;
};

// Everything extraction found in one frame. Reused across frames by the extractor.
struct Candidates {
  cv::Size image_size;
  RunSilhouette silhouette;         // the kept component
  CentreOfGravity centre;
  std::vector<cv::Point> contour;   // outer border, clockwise on screen, image pixels
  std::vector<float> f;             // geodesic distance at each contour pixel, pixels
  std::vector<float> g;             // f after H-maxima filtering
  float h_used = 0;                 // H of the final filtering, pixels
  int h_retries = 0;                // kIntra: how many times H was raised
  std::vector<CircularMaximum> maxima;  // in contour order
  cv::Mat distance;                 // CV_32FC1 map when keep_distance_map (else empty)
  int morphological_iterations = 0; // kMorphological: dilations until idempotence
  ExtractionTimings timings;

  bool empty() const { return silhouette.empty(); }
  // The hand-off to labelling (plain data, no OpenCV).
  FrameCandidates ToFrameCandidates(int frame) const;
};

class Extractor {
 public:
  explicit Extractor(const ExtractionOptions& options);

  // Checks the options once; Run() assumes they are valid.
  Status Validate() const;

  // Extracts the crucial-point candidates of `mask` (CV_8UC1, non-zero = person, any size).
  // An empty mask is not an error: `out` then has no silhouette and no maxima. Returns an
  // error only for a mask of the wrong type.
  Status Run(const cv::Mat& mask, Candidates* out);

  const ExtractionOptions& options() const { return options_; }

 private:
  void FilterAndFindMaxima(Candidates* out);

  ExtractionOptions options_;
  SilhouetteContext silhouette_context_;
  GeodesicContext geodesic_context_;
  std::vector<float> scratch_;
};

}  // namespace geomocap::features
