#include "geomocap/synth/stick_figure.h"

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace geomocap::synth {
namespace {

constexpr double kPi = std::numbers::pi;

cv::Point2d Direction(double degrees_from_down, bool subject_left) {
  const double a = degrees_from_down * kPi / 180.0;
  // The subject's left side is on the image's right (they face the camera).
  const double sx = subject_left ? 1.0 : -1.0;
  return {sx * std::sin(a), std::cos(a)};
}

// Shift-based sub-pixel drawing: OpenCV draws with fixed-point coordinates when `shift` > 0.
constexpr int kShift = 4;
cv::Point Fixed(cv::Point2d p) {
  return {static_cast<int>(std::lround(p.x * (1 << kShift))), static_cast<int>(std::lround(p.y * (1 << kShift)))};
}

void Capsule(cv::Mat* mask, cv::Point2d a, cv::Point2d b, double thickness) {
  const int radius = static_cast<int>(std::lround(thickness / 2 * (1 << kShift)));
  cv::circle(*mask, Fixed(a), radius, cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
  cv::circle(*mask, Fixed(b), radius, cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
  const cv::Point2d d = b - a;
  const double len = std::hypot(d.x, d.y);
  if (len <= 0) return;
  const cv::Point2d n(-d.y / len * thickness / 2, d.x / len * thickness / 2);
  const cv::Point quad[4] = {Fixed(a + n), Fixed(b + n), Fixed(b - n), Fixed(a - n)};
  cv::fillConvexPoly(*mask, quad, 4, cv::Scalar(255), cv::LINE_8, kShift);
}

}  // namespace

StickFigureTips DrawStickFigure(const StickFigurePose& pose, const StickFigureGeometry& g, cv::Mat* mask) {
  const double h = g.height_px;
  StickFigureTips tips;
  const cv::Point2d up = -Direction(pose.torso_lean, true);  // torso direction, pelvis -> neck
  const cv::Point2d side(-up.y, up.x);                        // toward the image's right
  const cv::Point2d pelvis = g.pelvis;
  const cv::Point2d neck = pelvis + up * (g.torso_length * h);
  tips.neck = neck;

  // Torso: a wide capsule from pelvis to a bit below the neck.
  Capsule(mask, pelvis, neck - up * (0.03 * h), g.torso_width * h);
  const cv::Point2d head_centre = neck + up * (g.neck_length * h);
  Capsule(mask, neck, head_centre, 0.05 * h);
  cv::circle(*mask, Fixed(head_centre), static_cast<int>(std::lround(g.head_radius * h * (1 << kShift))),
             cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
  tips.head = head_centre + up * (g.head_radius * h);

  auto arm = [&](bool left, double upper_deg, double fore_deg, cv::Point2d* wrist, cv::Point2d* tip) {
    const cv::Point2d shoulder = neck - up * (0.02 * h) + side * ((left ? 1 : -1) * g.shoulder_half_width * h);
    const cv::Point2d elbow = shoulder + Direction(upper_deg, left) * (g.upper_arm * h);
    const cv::Point2d fore_dir = Direction(fore_deg, left);
    *wrist = elbow + fore_dir * (g.forearm * h);
    const cv::Point2d hand_end = *wrist + fore_dir * (g.hand * h);
    Capsule(mask, shoulder, elbow, g.arm_thickness * h);
    Capsule(mask, elbow, *wrist, g.arm_thickness * h);
    Capsule(mask, *wrist, hand_end, g.hand_thickness * h);
    *tip = hand_end + fore_dir * (g.hand_thickness * h / 2);
  };
  arm(true, pose.left_upper_arm, pose.left_forearm, &tips.left_wrist, &tips.left_hand);
  arm(false, pose.right_upper_arm, pose.right_forearm, &tips.right_wrist, &tips.right_hand);

  auto leg = [&](bool left, double thigh_deg, double shin_deg, cv::Point2d* ankle, cv::Point2d* tip) {
    const cv::Point2d hip = pelvis + side * ((left ? 1 : -1) * g.hip_half_width * h);
    const cv::Point2d knee = hip + Direction(thigh_deg, left) * (g.thigh * h);
    const cv::Point2d shin_dir = Direction(shin_deg, left);
    *ankle = knee + shin_dir * (g.shin * h);
    // Feet point outward and a little down, as seen from the front.
    const cv::Point2d foot_dir = Direction(shin_deg + 60, left);
    const cv::Point2d toe = *ankle + foot_dir * (g.foot * h);
    Capsule(mask, hip, knee, g.leg_thickness * h);
    Capsule(mask, knee, *ankle, g.leg_thickness * h);
    Capsule(mask, *ankle, toe, g.leg_thickness * 0.8 * h);
    *tip = toe + foot_dir * (g.leg_thickness * 0.4 * h);
  };
  leg(true, pose.left_thigh, pose.left_shin, &tips.left_ankle, &tips.left_foot);
  leg(false, pose.right_thigh, pose.right_shin, &tips.right_ankle, &tips.right_foot);
  return tips;
}

bool NamedStickFigurePose(const std::string& name, StickFigurePose* p) {
  StickFigurePose pose;
  if (name == "stand") {
    // defaults: arms hanging close to the body
  } else if (name == "star") {
    pose.left_upper_arm = pose.right_upper_arm = 120;
    pose.left_forearm = pose.right_forearm = 130;
    pose.left_thigh = pose.right_thigh = pose.left_shin = pose.right_shin = 25;
  } else if (name == "t_pose") {
    pose.left_upper_arm = pose.right_upper_arm = pose.left_forearm = pose.right_forearm = 90;
    pose.left_thigh = pose.right_thigh = pose.left_shin = pose.right_shin = 8;
  } else if (name == "wave") {
    pose.right_upper_arm = 100;
    pose.right_forearm = 160;
    pose.left_upper_arm = 35;
    pose.left_forearm = 20;
    pose.left_thigh = pose.right_thigh = pose.left_shin = pose.right_shin = 10;
  } else if (name == "arms_up") {
    pose.left_upper_arm = pose.right_upper_arm = 160;
    pose.left_forearm = pose.right_forearm = 170;
    pose.left_thigh = pose.right_thigh = pose.left_shin = pose.right_shin = 12;
  } else if (name == "jump") {
    pose.left_upper_arm = pose.right_upper_arm = 140;
    pose.left_forearm = pose.right_forearm = 150;
    pose.left_thigh = pose.right_thigh = 35;
    pose.left_shin = pose.right_shin = 15;
  } else if (name == "kick") {
    pose.left_upper_arm = 60;
    pose.left_forearm = 70;
    pose.right_upper_arm = 45;
    pose.right_forearm = 50;
    pose.left_thigh = 70;
    pose.left_shin = 80;
    pose.right_thigh = pose.right_shin = 2;
    pose.torso_lean = -8;
  } else if (name == "crouch") {
    pose.left_upper_arm = pose.right_upper_arm = 50;
    pose.left_forearm = pose.right_forearm = 80;
    pose.left_thigh = pose.right_thigh = 60;
    pose.left_shin = pose.right_shin = 5;
  } else {
    return false;
  }
  *p = pose;
  return true;
}

StickFigurePose Blend(const StickFigurePose& a, const StickFigurePose& b, double t) {
  auto mix = [t](double x, double y) { return x + (y - x) * t; };
  StickFigurePose r;
  r.left_upper_arm = mix(a.left_upper_arm, b.left_upper_arm);
  r.left_forearm = mix(a.left_forearm, b.left_forearm);
  r.right_upper_arm = mix(a.right_upper_arm, b.right_upper_arm);
  r.right_forearm = mix(a.right_forearm, b.right_forearm);
  r.left_thigh = mix(a.left_thigh, b.left_thigh);
  r.left_shin = mix(a.left_shin, b.left_shin);
  r.right_thigh = mix(a.right_thigh, b.right_thigh);
  r.right_shin = mix(a.right_shin, b.right_shin);
  r.torso_lean = mix(a.torso_lean, b.torso_lean);
  return r;
}

}  // namespace geomocap::synth
