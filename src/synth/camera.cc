#include "geomocap/synth/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace geomocap::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double FactorAt(const CameraOptions& o, int frame, int num_frames) {
  if (num_frames < 2) return o.distance_factor_start;
  const double t = static_cast<double>(frame) / static_cast<double>(num_frames - 1);
  return o.distance_factor_start + t * (o.distance_factor_end - o.distance_factor_start);
}

// Every sphere of every frame fits inside the margin.
bool Fits(const ViewRig& rig, std::span<const std::vector<Primitive>> frames) {
  const int n = static_cast<int>(frames.size());
  const double mx = rig.options.margin * rig.options.image_size.width;
  const double my = rig.options.margin * rig.options.image_size.height;
  for (int k = 0; k < n; ++k) {
    const Camera cam = CameraAt(rig, k, n);
    for (const Primitive& p : frames[static_cast<size_t>(k)]) {
      for (int e = 0; e < 2; ++e) {
        const Eigen::Vector3d& x = e == 0 ? p.a : p.b;
        const double r = e == 0 ? p.radius_a : p.radius_b;
        const Eigen::Vector3d c = cam.ToCamera(x);
        if (cam.projection == Projection::kPinhole && c.z() < r + 0.05) return false;
        Eigen::Vector2d px;
        cam.Project(x, &px);
        const double rp = cam.ProjectRadius(r, c.z());
        if (px.x() - rp < mx || px.y() - rp < my || px.x() + rp > cam.image_size.width - mx ||
            px.y() + rp > cam.image_size.height - my)
          return false;
      }
    }
  }
  return true;
}

}  // namespace

bool Camera::Project(const Eigen::Vector3d& world, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d c = ToCamera(world);
  if (projection == Projection::kOrthographic) {
    *pixel = principal_point + focal_px * c.head<2>();
    return true;
  }
  const double z = std::max(c.z(), 1e-9);
  *pixel = principal_point + (focal_px / z) * c.head<2>();
  return c.z() > 1e-9;
}

double Camera::ProjectLength(double length_m, double depth_m) const {
  if (projection == Projection::kOrthographic) return focal_px * length_m;
  return depth_m > 1e-9 ? focal_px * length_m / depth_m : 0.0;
}

double Camera::ProjectRadius(double radius_m, double depth_m) const {
  if (projection == Projection::kOrthographic) return focal_px * radius_m;
  // The half-angle of the cone tangent to the sphere: slightly more than f r / z up close.
  const double d2 = depth_m * depth_m - radius_m * radius_m;
  return d2 > 1e-12 ? focal_px * radius_m / std::sqrt(d2) : 0.0;
}

Status CameraOptions::Validate() const {
  if (image_size.width < 16 || image_size.height < 16 || image_size.width > 16384 || image_size.height > 16384)
    return InvalidArgumentError("camera.image_size must be between 16 and 16384 pixels on each side");
  if (!(fov_y_deg > 0 && fov_y_deg < 170)) return InvalidArgumentError("camera.fov_y_deg must be in (0, 170) degrees");
  if (!(fill > 0 && fill <= 1)) return InvalidArgumentError("camera.fill must be in (0, 1]");
  if (!(margin >= 0 && margin < 0.4)) return InvalidArgumentError("camera.margin must be in [0, 0.4)");
  if (!(distance_factor_start > 0.05 && distance_factor_start < 100))
    return InvalidArgumentError("camera.distance_factor_start must be in (0.05, 100)");
  if (!(distance_factor_end > 0.05 && distance_factor_end < 100))
    return InvalidArgumentError("camera.distance_factor_end must be in (0.05, 100)");
  return Status::Ok();
}

Eigen::Matrix3d ViewRotation(const ViewOptions& view) {
  const double yaw = view.yaw_deg * kDeg, pitch = std::clamp(view.pitch_deg, -89.0, 89.0) * kDeg;
  // From the subject toward the camera.
  const Eigen::Vector3d back(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
  const Eigen::Vector3d z = -back;
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

ViewRig FrameView(const CameraOptions& options, const ViewOptions& view, double height_m,
                  std::span<const std::vector<Primitive>> frames) {
  ViewRig rig;
  rig.options = options;
  rig.view = view;
  rig.rotation = ViewRotation(view);
  // The motion's extent in camera axes, about the world origin.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& body : frames) {
    for (const Primitive& p : body) {
      for (int e = 0; e < 2; ++e) {
        const Eigen::Vector3d c = rig.rotation.transpose() * (e == 0 ? p.a : p.b);
        const double r = e == 0 ? p.radius_a : p.radius_b;
        lo = lo.cwiseMin(c - Eigen::Vector3d::Constant(r));
        hi = hi.cwiseMax(c + Eigen::Vector3d::Constant(r));
      }
    }
  }
  if (frames.empty() || lo.x() > hi.x()) {
    lo = Eigen::Vector3d(-0.5, -height_m, -0.5);
    hi = Eigen::Vector3d(0.5, 0, 0.5);
  }
  rig.target = rig.rotation * (0.5 * (lo + hi));
  const double w = options.image_size.width, h = options.image_size.height;
  const double f_min = std::min(options.distance_factor_start, options.distance_factor_end);
  if (options.projection == Projection::kOrthographic) {
    const Eigen::Vector3d half = 0.5 * (hi - lo);
    const double s_fill = options.fill * h / height_m;
    const double s_w = f_min * w * (0.5 - options.margin) / std::max(half.x(), 1e-6);
    const double s_h = f_min * h * (0.5 - options.margin) / std::max(half.y(), 1e-6);
    rig.scale_px_per_m = std::min({s_fill, s_w, s_h}) * 0.999;
    rig.distance_m = 10 + (hi.z() - lo.z());  // only places the camera in front of the body
    return rig;
  }
  const double focal = 0.5 * h / std::tan(0.5 * options.fov_y_deg * kDeg);
  rig.distance_m = focal * height_m / (options.fill * h);
  for (int i = 0; i < 400 && !Fits(rig, frames); ++i) rig.distance_m *= 1.03;
  return rig;
}

Camera CameraAt(const ViewRig& rig, int frame, int num_frames) {
  Camera cam;
  cam.projection = rig.options.projection;
  cam.image_size = rig.options.image_size;
  cam.rotation = rig.rotation;
  cam.principal_point = Eigen::Vector2d(0.5 * cam.image_size.width, 0.5 * cam.image_size.height);
  const double factor = FactorAt(rig.options, frame, num_frames);
  if (cam.projection == Projection::kOrthographic) {
    cam.focal_px = rig.scale_px_per_m / factor;
    cam.position = rig.target - rig.distance_m * rig.rotation.col(2);
  } else {
    cam.focal_px = 0.5 * cam.image_size.height / std::tan(0.5 * rig.options.fov_y_deg * kDeg);
    cam.position = rig.target - rig.distance_m * factor * rig.rotation.col(2);
  }
  return cam;
}

const char* ProjectionName(Projection projection) {
  return projection == Projection::kOrthographic ? "orthographic" : "pinhole";
}

bool ParseProjection(const std::string& name, Projection* projection) {
  if (name == "orthographic") *projection = Projection::kOrthographic;
  else if (name == "pinhole") *projection = Projection::kPinhole;
  else return false;
  return true;
}

}  // namespace geomocap::synth
