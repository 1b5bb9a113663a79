// Rasterising the body into masks and label regions, and the per-frame ground truth of
// docs/GROUND_TRUTH.md (tips, visibility, regions, joints).
//
// Projection of a primitive: its two end spheres become discs (centre projected, radius
// ProjectRadius at the centre's depth) and the primitive becomes the convex hull of the two
// discs: exactly the capsule's outline under an orthographic camera, and the usual
// approximation under a pinhole one (a sphere's true outline is a slightly larger ellipse).
// Discs and hulls are filled with OpenCV primitives at 1/16 pixel precision into buffers the
// caller owns and reuses: a 640x480 mask costs tens of microseconds (bench/synth_bench.cc).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geomocap/synth/body.h"
#include "geomocap/synth/camera.h"

namespace geomocap::synth {

// A projected primitive: two discs in image pixels.
struct Primitive2D {
  cv::Point2d a, b;  // pixels
  double radius_a = 0, radius_b = 0;  // pixels
  BodyPart part = BodyPart::kChest;
  bool in_front = true;  // false when an end is behind a pinhole camera: not drawn
};

// Projects `body` through `camera` into `out` (resized to body.size(); no allocation once warm).
void ProjectBody(std::span<const Primitive> body, const Camera& camera, std::vector<Primitive2D>* out);

// Fills `mask` (created as CV_8UC1 of `size`, cleared) with 255 where a primitive whose part
// is not in `exclude_parts` (PartBit mask) lies.
void RasteriseMask(std::span<const Primitive2D> body, cv::Size size, uint32_t exclude_parts, cv::Mat* mask);

// Draws one primitive with `value` into `image` (CV_8UC1), leaving other pixels alone.
void DrawPrimitive(const Primitive2D& p, uint8_t value, cv::Mat* image);

// Per-frame ground truth of one view.
struct FrameTruth {
  int silhouette_area = 0;                            // mask pixels
  std::array<Eigen::Vector2d, kNumLabels> tips;       // pixels: the end of each extremity
  // GROUND_TRUTH.md's rule (truth.json version 2): the extremity protrudes, i.e. it is
  // visible_overlap and its tip lies at least the margin away from the rest of the body.
  std::array<bool, kNumLabels> visible{};
  // The version 1 rule alone: at least half of the region within one extremity radius of the
  // tip lies outside the body drawn without the limb (a hand laid against the hip passes).
  std::array<bool, kNumLabels> visible_overlap{};
  // Pixels from the tip to the nearest pixel of the body drawn without the limb
  // (ProtrusionParts): how far the extremity stands out; 0 when the tip lies on the rest of
  // the body.
  std::array<double, kNumLabels> clearance_px{};
  std::vector<Eigen::Vector2d> joints_2d;             // pixels, one per skeleton joint
};

// Scratch buffers of the ground truth, sized once.
struct TruthContext {
  cv::Mat without_limb;  // the body drawn without one limb
  cv::Mat scratch;       // one region at a time
};

// Pixels from `p` (image pixels; pixel (x, y) is centred on integer x, y) to the nearest
// non-zero pixel of `mask` (CV_8UC1), or `cap` when none is nearer. Searches rows outward from
// `p` and stops once a row is farther than the best distance: cost grows with the answer, not
// the image.
double DistanceToMask(const cv::Mat& mask, const Eigen::Vector2d& p, double cap);

// The 2D tip of each label: the point of the extremity's far disc farthest along the projected
// axis of its primitive (the end of the round cap), i.e. a point of the silhouette's outline
// unless something else covers it. Falls back to the projected end centre when the extremity
// points at the camera (axis shorter than 1e-6 px).
std::array<Eigen::Vector2d, kNumLabels> ProjectedTips(std::span<const Primitive2D> body);

// Regions (bit 1 << label, GROUND_TRUTH.md), tips and visibility of the frame whose projected
// body is `body` and whose mask is `mask` (from RasteriseMask with no exclusion). `regions` is
// created as CV_8UC1 of the mask's size. Visibility by protrusion (thesis 3.5: a missed
// detection is an extremity "distinguishable by visual inspection"): visible_overlap (at least
// half of the label region's pixels within one extremity radius of the tip lie outside the body
// drawn without the label's limb) and clearance_px >= `margin_px`. With `margin_px` = 0 the two
// rules agree; sequence.h sets the margin as a share of the subject's height in the image.
void ComputeRegionsAndVisibility(std::span<const Primitive2D> body, const cv::Mat& mask, double margin_px,
                                 TruthContext* context, cv::Mat* regions, FrameTruth* truth);

}  // namespace geomocap::synth
