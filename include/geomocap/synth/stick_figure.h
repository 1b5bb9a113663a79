// A 2D figure drawn from capsules: silhouettes whose extremities are known exactly.
//
// Crucial-point extraction and labelling are tested on shapes where the answer is known by
// construction; this figure gives a person-like silhouette (head, torso, two-segment arms and
// legs, hands, feet) in any pose together with the exact tip of each extremity. It also draws
// the project's own bundled sample masks (examples/sample_masks), so no third-party silhouette
// needs to be shipped. The subject faces the camera: their right side is on the image's left.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace geomocap::synth {

// Limb directions as angles in degrees away from straight down, in the image plane; positive
// angles move the limb outward, away from the body's midline (abduction), so a symmetric pose
// has equal left and right values. 90 = horizontal, 180 = straight up.
struct StickFigurePose {
  double left_upper_arm = 10, left_forearm = 10;
  double right_upper_arm = 10, right_forearm = 10;
  double left_thigh = 4, left_shin = 4;
  double right_thigh = 4, right_shin = 4;
  double torso_lean = 0;  // degrees, positive leans the upper body toward the image's right
};

// Proportions as fractions of the standing height (head top to sole).
struct StickFigureGeometry {
  double height_px = 200;        // standing height in pixels
  cv::Point2d pelvis{160, 120};  // image pixels
  double head_radius = 0.065, neck_length = 0.10, torso_length = 0.30, torso_width = 0.15;
  double shoulder_half_width = 0.10, upper_arm = 0.17, forearm = 0.14, hand = 0.07;
  double hip_half_width = 0.055, thigh = 0.235, shin = 0.235, foot = 0.06;
  double arm_thickness = 0.05, leg_thickness = 0.07, hand_thickness = 0.04;
};

// The exact end of each extremity: the farthest point of its capsule's round cap (image
// pixels), and the joint where the extremity starts (wrist, ankle; the neck for the head).
struct StickFigureTips {
  cv::Point2d head, left_hand, right_hand, left_foot, right_foot;
  cv::Point2d neck, left_wrist, right_wrist, left_ankle, right_ankle;
};

// Draws the figure (255) onto `mask` (CV_8UC1, left as it is elsewhere) and returns its tips.
StickFigureTips DrawStickFigure(const StickFigurePose& pose, const StickFigureGeometry& geometry, cv::Mat* mask);

// Named poses: "stand", "star", "t_pose", "wave", "arms_up", "jump", "kick", "crouch".
// Returns false for an unknown name.
bool NamedStickFigurePose(const std::string& name, StickFigurePose* pose);

// Linear blend of two poses (t in [0, 1]).
StickFigurePose Blend(const StickFigurePose& a, const StickFigurePose& b, double t);

}  // namespace geomocap::synth
