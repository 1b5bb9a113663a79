// The rig as a volume an image can be compared with (issue 21): capsules hung on its joints, a
// camera that projects them, a silhouette as plain arrays, and the two quality measures that
// need no ground truth (the projected body's overlap with the silhouette, and how far each
// labelled point lies from its extremity on the fitted body).
//
// No image library here: the pipeline turns a mask into a SilhouetteField (a signed distance
// on a coarse grid laid over the image, and sample points inside the person) and hands it over.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "geomocap/core/status.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::ik {

// A capsule with linearly varying radius, rigid in one joint's frame: the convex hull of a
// sphere of radius_start at `start` and one of radius_end at `end` (both points of that
// joint's frame, skeleton units).
struct Capsule {
  int joint = -1;
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();
  double radius_start = 0, radius_end = 0;  // skeleton units
};

// The body: capsules on the roles of a humanoid map, sized by the standing height. Radii are
// fractions of the height: an average adult's segment girths (Drillis and Contini, rounded: the
// head 0.062, the neck 0.028, the trunk 0.06-0.072, the upper arm 0.032-0.028, the forearm
// 0.027-0.022, the hand 0.022-0.02, the thigh 0.055-0.042, the shin 0.04-0.028, the foot
// 0.03-0.025). Every capsule joins a role to a role whose joint hangs directly below it (or is
// its End Site); two roles further apart are joined at their rest-pose distance.
struct BodyModel {
  std::vector<Capsule> capsules;
  double height = 1;  // the standing height the radii were sized for, skeleton units
};

// `roles` resolved on `skeleton`; `height` its standing height in its own units (metres for
// the capture's rig); `radius_scale` multiplies every radius. InvalidArgument for a role the
// map leaves unresolved or a non-positive height.
StatusOr<BodyModel> MakeBodyModel(const rig::Skeleton& skeleton, const rig::ResolvedBoneMap& roles, double height,
                                  double radius_scale = 1.0);

// An affine camera: image pixels = a * P + b for a world point P (skeleton units). The
// uncalibrated views of thesis 4.1 are orthographic (fusion::ViewCamera); a weak-perspective
// or orthographic model of any camera has this form.
struct AffineCamera {
  Eigen::Matrix<double, 2, 3> a = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Eigen::Vector2d Project(const Eigen::Vector3d& p) const { return a * p + b; }
  // Image pixels per skeleton unit (the mean length of a's rows): the scale the fit divides
  // pixel residuals by, so that every residual is in skeleton units.
  double PixelsPerUnit() const { return 0.5 * (a.row(0).norm() + a.row(1).norm()); }
};

// A person's silhouette in one view, for the fit: a grid of cells over (a crop of) the image.
// Cell (col, row) is centred on image pixel origin + cell_px * (col, row).
struct SilhouetteField {
  int cols = 0, rows = 0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // image pixels of cell (0, 0)'s centre
  double cell_px = 1;                                // image pixels per cell, > 0
  // Per cell, row-major: the distance from the cell's centre to the silhouette's boundary in
  // image pixels, > 0 inside the person, < 0 outside.
  std::vector<float> signed_distance;
  // Image pixels of points inside the person, spread over it: what the body must cover.
  std::vector<Eigen::Vector2d> samples;
  // Image pixels of the person's height (the silhouette's, for the quality measures' units).
  double height_px = 0;

  bool Validate() const;  // sizes agree, cell_px > 0
  bool Inside(int col, int row) const { return signed_distance[static_cast<size_t>(row) * static_cast<size_t>(cols) + static_cast<size_t>(col)] > 0; }
  // The signed distance at image pixel `p` (bilinear between cell centres; beyond the grid, the
  // border's value minus the distance to the grid) and its gradient in image pixels.
  double SignedDistance(const Eigen::Vector2d& p, Eigen::Vector2d* gradient = nullptr) const;
};

// World transforms of every joint (positions and rotations, skeleton units), as
// rig::ComputeWorldTransforms gives them, for the measures below.
struct JointFrames {
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Matrix3d> rotation;
};

// The body's capsules in one image: per capsule, its end points (pixels) and radii (pixels).
struct ProjectedCapsule {
  Eigen::Vector2d a, b;
  double radius_a = 0, radius_b = 0;
};
void ProjectBody(const BodyModel& body, const JointFrames& frames, const AffineCamera& camera, std::vector<ProjectedCapsule>* out);

// Intersection over union of the projected body with the silhouette, counted on the field's
// cells (the body's cells outside the grid count in the union). `scratch` is reused.
double SilhouetteIoU(std::span<const ProjectedCapsule> body, const SilhouetteField& field, std::vector<uint8_t>* scratch);

}  // namespace geomocap::ik
