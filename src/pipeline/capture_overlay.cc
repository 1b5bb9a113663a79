#include "geomocap/pipeline/capture_overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "geomocap/rig/kinematics.h"

namespace geomocap::pipeline {
namespace {

void FitProjection(const std::vector<Eigen::Vector2d>& world, const std::vector<Eigen::Vector2d>& image, OverlayProjection* p) {
  if (world.size() < 2) return;
  Eigen::Vector2d mw = Eigen::Vector2d::Zero(), mi = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < world.size(); ++i) {
    mw += world[i];
    mi += image[i];
  }
  mw /= static_cast<double>(world.size());
  mi /= static_cast<double>(world.size());
  double num = 0, den = 0;
  for (size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector2d w = world[i] - mw, m = image[i] - mi;
    num += w.x() * m.x() - w.y() * m.y();
    den += w.squaredNorm();
  }
  if (den < 1e-6 || num <= 0) return;  // points in one place, or a fit upside down: keep the last
  p->scale = num / den;
  p->u0 = mi.x() - p->scale * mw.x();
  p->v0 = mi.y() + p->scale * mw.y();
}

}  // namespace

cv::Scalar LabelColour(int label) {
  if (label == 0) return {0, 0, 255};
  return label <= 2 ? cv::Scalar(0, 200, 0) : cv::Scalar(255, 80, 0);
}

void DrawTrackedLabels(const label::TrackedFrame& labels, cv::Mat* image) {
  for (int k = 0; k < fusion::kNumLabels; ++k) {
    const label::TrackedLabel& l = labels.labels[static_cast<size_t>(k)];
    if (l.state == label::LabelState::kNone) continue;
    const cv::Point p(static_cast<int>(std::lround(l.position.x)), static_cast<int>(std::lround(l.position.y)));
    if (l.state == label::LabelState::kTracked) cv::circle(*image, p, 5, LabelColour(k), cv::FILLED, cv::LINE_AA);
    if (l.state == label::LabelState::kDetected) cv::circle(*image, p, 6, LabelColour(k), 2, cv::LINE_AA);
    if (l.state == label::LabelState::kInferred) cv::drawMarker(*image, p, LabelColour(k), cv::MARKER_TILTED_CROSS, 10, 2);
  }
}

void DrawCaptureOverlay(const CaptureRunner& runner, const PoseFrame* pose, const CaptureFrameQuality& quality,
                        OverlayProjection* projection, cv::Mat* bgr) {
  const TrackLabeller& labeller = runner.front_labeller();
  const label::TrackedFrame& labels = runner.front_labels();
  if (!labeller.candidates().empty()) {
    std::vector<std::vector<cv::Point>> outline{labeller.candidates().contour};
    cv::polylines(*bgr, outline, true, cv::Scalar(0, 230, 255), 1, cv::LINE_AA);
  }
  const auto& camera = runner.points().cameras[0];
  if (pose != nullptr && camera && pose->frame == quality.frame) {
    // The fitted body through the very camera the fit used: its capsules' outlines (cyan), the
    // skeleton (white), the fit's quality in the corner.
    const Pose3dRunner& poser = runner.poser();
    const rig::Skeleton& s = poser.skeleton();
    std::vector<Eigen::Isometry3d> world(s.joints.size());
    if (rig::ComputeWorldTransforms(s, pose->pose, world)) {
      ik::JointFrames frames;
      for (const Eigen::Isometry3d& w : world) frames.position.push_back(w.translation()), frames.rotation.push_back(w.rotation());
      const ik::AffineCamera cam = poser.Camera(*camera);
      std::vector<ik::ProjectedCapsule> body;
      ik::ProjectBody(poser.body(), frames, cam, &body);
      auto pt = [](const Eigen::Vector2d& p) { return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))); };
      const cv::Scalar cyan(255, 220, 0);
      for (const ik::ProjectedCapsule& c : body) {
        const Eigen::Vector2d d = c.b - c.a;
        const Eigen::Vector2d n = d.norm() > 1e-9 ? Eigen::Vector2d(-d.y(), d.x()) / d.norm() : Eigen::Vector2d(1, 0);
        cv::line(*bgr, pt(c.a + c.radius_a * n), pt(c.b + c.radius_b * n), cyan, 1, cv::LINE_AA);
        cv::line(*bgr, pt(c.a - c.radius_a * n), pt(c.b - c.radius_b * n), cyan, 1, cv::LINE_AA);
        cv::circle(*bgr, pt(c.a), static_cast<int>(std::lround(c.radius_a)), cyan, 1, cv::LINE_AA);
        cv::circle(*bgr, pt(c.b), static_cast<int>(std::lround(c.radius_b)), cyan, 1, cv::LINE_AA);
      }
      for (size_t j = 0; j < s.joints.size(); ++j) {
        const cv::Point a = pt(cam.Project(world[j].translation()));
        if (s.joints[j].parent >= 0) cv::line(*bgr, pt(cam.Project(world[static_cast<size_t>(s.joints[j].parent)].translation())), a, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
        if (s.joints[j].end_site) cv::line(*bgr, a, pt(cam.Project(world[j] * *s.joints[j].end_site)), cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
      }
      for (size_t j = 0; j < s.joints.size(); ++j) cv::circle(*bgr, pt(cam.Project(world[j].translation())), 2, cv::Scalar(40, 40, 40), cv::FILLED, cv::LINE_AA);
      char fit[96];
      std::snprintf(fit, sizeof fit, "IoU %.2f  labels %.1f%%", quality.silhouette_iou[0], 100 * std::max(0.0, quality.label_distance));
      const cv::Scalar colour = quality.poor_fit ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 255, 255);
      cv::putText(*bgr, fit, cv::Point(6, 36), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
      cv::putText(*bgr, fit, cv::Point(6, 36), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
    }
  } else if (pose != nullptr) {
    const Pose3dRunner& poser = runner.poser();
    const rig::Skeleton& s = poser.skeleton();
    std::vector<Eigen::Isometry3d> world(s.joints.size());
    if (rig::ComputeWorldTransforms(s, pose->pose, world)) {
      std::vector<Eigen::Vector2d> w, img;
      for (int k = 0; k < fusion::kNumLabels; ++k) {
        const label::TrackedLabel& l = labels.labels[static_cast<size_t>(k)];
        if (l.state != label::LabelState::kDetected && l.state != label::LabelState::kTracked) continue;
        const rig::ResolvedBonePoint& r = poser.roles()[static_cast<size_t>(kExtremityRoles[static_cast<size_t>(k)])];
        if (r.joint < 0) continue;
        const Eigen::Isometry3d& t = world[static_cast<size_t>(r.joint)];
        const rig::Joint& joint = s.joints[static_cast<size_t>(r.joint)];
        const Eigen::Vector3d tip = r.end_site && joint.end_site ? Eigen::Vector3d(t * *joint.end_site) : t.translation();
        w.emplace_back(tip.x(), tip.y());
        img.emplace_back(l.position.x, l.position.y);
      }
      FitProjection(w, img, projection);
      if (projection->scale > 0) {
        auto px = [&](const Eigen::Vector3d& p) {
          return cv::Point(static_cast<int>(std::lround(projection->u0 + projection->scale * p.x())),
                           static_cast<int>(std::lround(projection->v0 - projection->scale * p.y())));
        };
        for (size_t j = 0; j < s.joints.size(); ++j) {
          const cv::Point a = px(world[j].translation());
          if (s.joints[j].parent >= 0) cv::line(*bgr, px(world[static_cast<size_t>(s.joints[j].parent)].translation()), a, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
          if (s.joints[j].end_site) cv::line(*bgr, a, px(world[j] * *s.joints[j].end_site), cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
        }
        for (size_t j = 0; j < s.joints.size(); ++j) cv::circle(*bgr, px(world[j].translation()), 2, cv::Scalar(40, 40, 40), cv::FILLED, cv::LINE_AA);
      }
    }
  }
  DrawTrackedLabels(labels, bgr);
  std::string text = "frame " + std::to_string(quality.frame);
  if (quality.lost()) text += "  SILHOUETTE LOST";
  if (quality.merged) text += "  MERGED";
  if (quality.inferred()) text += "  inferred";
  if (quality.poor_fit) text += "  POOR FIT";
  const cv::Scalar colour = quality.lost() || quality.merged ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 255, 255);
  cv::putText(*bgr, text, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(*bgr, text, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
}

}  // namespace geomocap::pipeline
