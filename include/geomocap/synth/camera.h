// Cameras for synthetic sequences: orthographic and pinhole, front / side / any yaw and pitch,
// a distance that can change over time (the thesis's ballet sequence, 3.5, has the camera
// coming closer) and auto-framing so that the body fills a chosen share of the image.
#pragma once

#include <span>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "geomocap/core/status.h"
#include "geomocap/synth/body.h"

namespace geomocap::synth {

enum class Projection { kOrthographic, kPinhole };

// A posed camera for one frame. Camera frame as OpenCV: x right, y down, z forward (viewing
// direction); image pixels: origin top-left, x right, y down.
struct Camera {
  Projection projection = Projection::kPinhole;
  cv::Size image_size{640, 480};
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // camera axes in world: columns x, y, z
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // world metres (pinhole: the centre)
  // Pinhole: focal length in pixels. Orthographic: pixels per metre.
  double focal_px = 500;
  Eigen::Vector2d principal_point{320, 240};  // pixels

  // Camera-frame coordinates of a world point (metres).
  Eigen::Vector3d ToCamera(const Eigen::Vector3d& world) const {
    return rotation.transpose() * (world - position);
  }
  // Image pixels of a world point; false (pixels left as computed) when a pinhole point is not
  // in front of the camera.
  bool Project(const Eigen::Vector3d& world, Eigen::Vector2d* pixel) const;
  // Pixels spanned by a sphere of `radius_m` whose centre projects at camera depth `depth_m`:
  // f r / z for a pinhole (exact for the outline's size to first order), s r orthographic.
  double ProjectRadius(double radius_m, double depth_m) const;
  // Pixels spanned by a segment of `length_m` parallel to the image plane at camera depth
  // `depth_m`: f l / z for a pinhole (0 behind the camera), s l orthographic.
  double ProjectLength(double length_m, double depth_m) const;
};

// Where a view looks from. Yaw turns the camera about the world Y axis around the subject:
// 0 = front (camera on +Z looking at the subject's face), +90 = side (camera on +X, the
// subject's left; the orthogonal second view of thesis 4.1). Pitch > 0 raises the camera and
// looks down.
struct ViewOptions {
  std::string name = "front";  // folder name of the view
  double yaw_deg = 0;
  double pitch_deg = 0;
};

struct CameraOptions {
  Projection projection = Projection::kPinhole;
  cv::Size image_size{640, 480};  // pixels
  double fov_y_deg = 40;          // pinhole vertical field of view, degrees, (0, 170)
  // Share of the image height the standing height fills at distance factor 1 (auto-framing).
  // Lowered automatically when the whole motion would otherwise leave the image.
  double fill = 0.8;
  // Margin kept free on every side of the image over the whole motion, share of the size.
  double margin = 0.03;
  // Camera distance over the sequence as a multiple of the framed distance: linear from
  // `distance_factor_start` at the first frame to `distance_factor_end` at the last (ballet:
  // 1 -> 0.6, the subject grows by 1/0.6). Orthographic cameras scale by 1/factor instead.
  double distance_factor_start = 1.0;
  double distance_factor_end = 1.0;

  Status Validate() const;  // InvalidArgument naming the field
};

// Framing of one view for a whole sequence: a fixed look-at point and reference distance, the
// distance factor varying per frame.
struct ViewRig {
  CameraOptions options;
  ViewOptions view;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // world metres, the image centre
  double distance_m = 5;                             // pinhole reference distance (factor 1)
  double scale_px_per_m = 100;                       // orthographic reference scale (factor 1)
};

// The camera's axes for a yaw/pitch (columns: camera x, y, z in world).
Eigen::Matrix3d ViewRotation(const ViewOptions& view);

// Auto-framing: looks at the centre of the motion and picks the distance (pinhole) or scale
// (orthographic) so that a standing height `height_m` fills `options.fill` of the image height,
// then backs off until every primitive of every frame (`frames`: BuildBody outputs) stays
// inside the margin at every distance factor.
ViewRig FrameView(const CameraOptions& options, const ViewOptions& view, double height_m,
                  std::span<const std::vector<Primitive>> frames);

// The camera of frame `frame` of `num_frames`.
Camera CameraAt(const ViewRig& rig, int frame, int num_frames);

const char* ProjectionName(Projection projection);  // "orthographic", "pinhole"
bool ParseProjection(const std::string& name, Projection* projection);

}  // namespace geomocap::synth
