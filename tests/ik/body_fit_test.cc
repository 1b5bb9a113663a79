// The image fit (ik/body_fit.h): a pose of the vitruvian rig (1.75 m) recovered from its own
// silhouette and labels as one camera (and two) see them, with every label, with one removed,
// and with one moved onto a wrong spot, against a fit to the labels alone that the wrong label
// throws; the body model's IoU; limits held; bad inputs named.
#include "geomocap/ik/body_fit.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"

namespace geomocap::ik {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kHeight = 1.75;
constexpr double kPxPerM = 240 / kHeight;  // 240 px per height (a 640x480 frame's person)

// Tolerances, % of the height in the image: one camera leaves a bend toward it unseen, so its
// joints are held to the target for elbows and knees; two views to 3 %.
constexpr double kRecovered = 4.0;     // 7 cm
constexpr double kRecoveredTwo = 3.0;  // 5 cm
constexpr double kThrown = 8.0;        // a limb this far off has been thrown

using R = rig::BoneRole;

struct Fixture {
  rig::RigDefinition rig;
  rig::ResolvedBoneMap roles{};
  BodyModel body;
  AffineCamera front, side;
};

Fixture MakeFixture() {
  Fixture f;
  auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
  auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
  EXPECT_TRUE(rig.ok() && map.ok());
  f.rig = *rig;
  for (rig::Joint& j : f.rig.skeleton.joints) {
    j.rest_offset *= kHeight;
    if (j.end_site) *j.end_site *= kHeight;
  }
  auto roles = rig::ResolveBoneMap(*map, f.rig.skeleton);
  EXPECT_TRUE(roles.ok());
  f.roles = *roles;
  auto body = MakeBodyModel(f.rig.skeleton, f.roles, kHeight);
  EXPECT_TRUE(body.ok());
  f.body = *body;
  f.front.a << kPxPerM, 0, 0, 0, -kPxPerM, 0;
  f.front.b = Eigen::Vector2d(320, 440);
  f.side.a << 0, 0, -kPxPerM, 0, -kPxPerM, 0;
  f.side.b = Eigen::Vector2d(320, 440);
  return f;
}

void Set(const rig::Skeleton& s, rig::Pose* p, const char* joint, Eigen::Vector3d deg) {
  const int j = s.FindJoint(joint);
  ASSERT_GE(j, 0) << joint;
  p->local_rotations[static_cast<size_t>(j)] = rig::EulerToQuaternion(deg * kPi / 180, s.joints[static_cast<size_t>(j)].rotation_order);
}

// A pose with every limb away from the body in the image: the left arm raised, the right arm
// out and bent in the image plane (the shoulder turned a quarter about the bone, so that the
// elbow's hinge faces the camera: one camera sees the bend), the left leg out, a knee bent, the
// trunk leaning a little.
rig::Pose TruePose(const rig::Skeleton& s) {
  rig::Pose p = rig::RestPose(s);
  p.root_translation = Eigen::Vector3d(0.05, 0.9, 0);
  Set(s, &p, "spine", {5, 0, 4});
  Set(s, &p, "left_shoulder", {0, -10, 50});
  Set(s, &p, "left_elbow", {0, -30, 0});
  Set(s, &p, "right_shoulder", {90, 0, -20});
  Set(s, &p, "right_elbow", {0, 70, 0});
  Set(s, &p, "left_hip", {-10, 0, 20});
  Set(s, &p, "left_knee", {30, 0, 0});
  Set(s, &p, "right_hip", {-5, 0, -5});
  return p;
}

JointFrames Frames(const rig::Skeleton& s, const rig::Pose& p) {
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  EXPECT_TRUE(rig::ComputeWorldTransforms(s, p, world));
  JointFrames f;
  for (const auto& w : world) f.position.push_back(w.translation()), f.rotation.push_back(w.rotation());
  return f;
}

// The silhouette of the posed body as the pipeline would hand it over: the signed distance to
// the union of its projected capsules on a grid 80 cells tall, and the most interior cell of
// each 4 x 4 block inside as a sample.
SilhouetteField RenderField(const Fixture& f, const rig::Pose& pose, const AffineCamera& camera) {
  std::vector<ProjectedCapsule> body;
  ProjectBody(f.body, Frames(f.rig.skeleton, pose), camera, &body);
  SilhouetteField field;
  const double height_px = camera.PixelsPerUnit() * kHeight;
  field.cell_px = height_px / 80;
  Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
  for (const ProjectedCapsule& c : body) {
    const double r = std::max(c.radius_a, c.radius_b);
    lo = lo.cwiseMin(c.a.cwiseMin(c.b) - Eigen::Vector2d(r, r));
    hi = hi.cwiseMax(c.a.cwiseMax(c.b) + Eigen::Vector2d(r, r));
  }
  lo -= Eigen::Vector2d::Constant(0.3 * height_px);
  hi += Eigen::Vector2d::Constant(0.3 * height_px);
  field.origin = lo;
  field.cols = static_cast<int>((hi.x() - lo.x()) / field.cell_px) + 1;
  field.rows = static_cast<int>((hi.y() - lo.y()) / field.cell_px) + 1;
  field.height_px = height_px;
  field.signed_distance.resize(static_cast<size_t>(field.cols) * static_cast<size_t>(field.rows));
  for (int r = 0; r < field.rows; ++r) {
    for (int c = 0; c < field.cols; ++c) {
      const Eigen::Vector2d q = field.origin + field.cell_px * Eigen::Vector2d(c, r);
      double d = 1e30;
      for (const ProjectedCapsule& k : body) {
        const Eigen::Vector2d e = k.b - k.a;
        const double t = e.squaredNorm() > 1e-12 ? std::clamp((q - k.a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
        d = std::min(d, (q - k.a - t * e).norm() - (k.radius_a + t * (k.radius_b - k.radius_a)));
      }
      field.signed_distance[static_cast<size_t>(r) * static_cast<size_t>(field.cols) + static_cast<size_t>(c)] = static_cast<float>(-d);
    }
  }
  for (int r = 0; r < field.rows; r += 4) {
    for (int c = 0; c < field.cols; c += 4) {
      float best = 0;
      Eigen::Vector2d at = Eigen::Vector2d::Zero();
      for (int y = r; y < std::min(field.rows, r + 4); ++y) {
        for (int x = c; x < std::min(field.cols, c + 4); ++x) {
          const float v = field.signed_distance[static_cast<size_t>(y) * static_cast<size_t>(field.cols) + static_cast<size_t>(x)];
          if (v > best) best = v, at = field.origin + field.cell_px * Eigen::Vector2d(x, y);
        }
      }
      if (best > 0) field.samples.push_back(at);
    }
  }
  return field;
}

constexpr R kTips[] = {R::kHeadTop, R::kLeftHandTip, R::kRightHandTip, R::kLeftToe, R::kRightToe};

// The five labels where `camera` sees them on `pose`.
std::vector<ImageTarget> Labels(const Fixture& f, const rig::Pose& pose, const AffineCamera& camera) {
  const JointFrames frames = Frames(f.rig.skeleton, pose);
  std::vector<ImageTarget> out;
  for (R r : kTips) {
    const int j = f.roles[static_cast<size_t>(r)].joint;
    out.push_back({j, false, Eigen::Vector3d::Zero(), camera.Project(frames.position[static_cast<size_t>(j)]), 1.0});
  }
  return out;
}

// The largest image-plane distance of the limbs' joints (elbows, wrists, hand tips, knees,
// ankles, toes) between two poses, % of the height.
double LimbError2d(const Fixture& f, const rig::Pose& a, const rig::Pose& b, const AffineCamera& camera, std::initializer_list<R> roles) {
  const JointFrames fa = Frames(f.rig.skeleton, a), fb = Frames(f.rig.skeleton, b);
  double worst = 0;
  for (R r : roles) {
    const size_t j = static_cast<size_t>(f.roles[static_cast<size_t>(r)].joint);
    worst = std::max(worst, (camera.Project(fa.position[j]) - camera.Project(fb.position[j])).norm());
  }
  return 100 * worst / (camera.PixelsPerUnit() * kHeight);
}

const std::initializer_list<R> kLeftArm = {R::kLeftElbow, R::kLeftWrist, R::kLeftHandTip};
const std::initializer_list<R> kLimbs = {R::kLeftElbow, R::kLeftWrist, R::kLeftHandTip, R::kRightElbow, R::kRightWrist, R::kRightHandTip,
                                         R::kLeftKnee,  R::kLeftAnkle, R::kLeftToe,     R::kRightKnee, R::kRightAnkle, R::kRightToe};

// Solves from the rest pose, standing where the truth stands (as the pipeline starts a clip:
// the root under the silhouette's centre).
rig::Pose Fit(const Fixture& f, const FitProblem& problem, BodyFitter::Options options = {}) {
  BodyFitter fitter(f.rig.skeleton, f.rig.limits, f.body, options);
  EXPECT_TRUE(fitter.Validate().ok()) << fitter.Validate().message();
  rig::Pose pose = rig::RestPose(f.rig.skeleton);
  pose.root_translation.x() = TruePose(f.rig.skeleton).root_translation.x();
  BodyFitter::Summary summary;
  const Status s = fitter.Solve(problem, &pose, &summary);
  EXPECT_TRUE(s.ok()) << s.message();
  return pose;
}

// The pose `t` of the way from the rest pose to `to` (each joint's rotation slerped, the root
// moved along).
rig::Pose Between(const rig::Skeleton& s, const rig::Pose& to, double t) {
  rig::Pose p = rig::RestPose(s);
  p.root_translation = p.root_translation + t * (to.root_translation - p.root_translation);
  for (size_t j = 0; j < s.joints.size(); ++j) p.local_rotations[j] = Eigen::Quaterniond::Identity().slerp(t, to.local_rotations[j]);
  return p;
}

// A clip of `frames` frames moving from the rest pose into `truth`, fitted frame by frame (warm
// started, as the pipeline does) to what `views` see of it; `edit` changes each frame's
// evidence (a label taken away or moved). The last frame's fitted pose.
template <typename Edit>
rig::Pose FitMotion(const Fixture& f, const rig::Pose& truth, std::vector<const AffineCamera*> cameras, Edit edit, int frames = 12,
                    BodyFitter::Options options = {}, bool silhouettes = true) {
  BodyFitter fitter(f.rig.skeleton, f.rig.limits, f.body, options);
  rig::Pose pose = rig::RestPose(f.rig.skeleton);
  BodyFitter::Summary summary;
  for (int k = 0; k <= frames; ++k) {
    const rig::Pose at = Between(f.rig.skeleton, truth, static_cast<double>(k) / frames);
    std::vector<SilhouetteField> fields;
    fields.reserve(cameras.size());
    FitProblem problem;
    for (const AffineCamera* c : cameras) {
      fields.push_back(RenderField(f, at, *c));
      problem.views.push_back({*c, silhouettes ? &fields.back() : nullptr, Labels(f, at, *c)});
    }
    edit(&problem, at);
    const Status s = fitter.Solve(problem, &pose, &summary);
    EXPECT_TRUE(s.ok()) << s.message();
  }
  return pose;
}

TEST(BodyModel, ProjectedBodyOverlapsItsOwnSilhouette) {
  const Fixture f = MakeFixture();
  const rig::Pose truth = TruePose(f.rig.skeleton);
  const SilhouetteField field = RenderField(f, truth, f.front);
  std::vector<ProjectedCapsule> body;
  std::vector<uint8_t> scratch;
  ProjectBody(f.body, Frames(f.rig.skeleton, truth), f.front, &body);
  EXPECT_GT(SilhouetteIoU(body, field, &scratch), 0.95);  // the cells' centres on the same shapes
  // The rest pose beside it overlaps far less.
  ProjectBody(f.body, Frames(f.rig.skeleton, rig::RestPose(f.rig.skeleton)), f.front, &body);
  EXPECT_LT(SilhouetteIoU(body, field, &scratch), 0.6);
}

TEST(BodyFit, RecoversAPoseFromItsSilhouetteAndLabelsInOneCamera) {
  const Fixture f = MakeFixture();
  const rig::Pose truth = TruePose(f.rig.skeleton);
  const SilhouetteField field = RenderField(f, truth, f.front);
  FitProblem problem;
  problem.views.push_back({f.front, &field, Labels(f, truth, f.front)});
  const rig::Pose fitted = Fit(f, problem);
  EXPECT_LT(LimbError2d(f, fitted, truth, f.front, kLimbs), kRecovered);
  for (size_t j = 1; j < f.rig.skeleton.joints.size(); ++j) {
    EXPECT_TRUE(WithinLimits(fitted.local_rotations[j], f.rig.skeleton.joints[j].rotation_order, f.rig.limits[j])) << f.rig.skeleton.joints[j].name;
  }
}

TEST(BodyFit, AMissingLabelLeavesTheLimbToTheSilhouette) {
  const Fixture f = MakeFixture();
  const rig::Pose truth = TruePose(f.rig.skeleton);
  // The left hand's label is never seen while the arm rises.
  auto no_left_hand = [](FitProblem* p, const rig::Pose&) { p->views[0].targets.erase(p->views[0].targets.begin() + 1); };
  const rig::Pose fitted = FitMotion(f, truth, {&f.front}, no_left_hand);
  EXPECT_LT(LimbError2d(f, fitted, truth, f.front, kLeftArm), kRecovered);
  EXPECT_LT(LimbError2d(f, fitted, truth, f.front, kLimbs), kRecovered);
  // Without the silhouette the arm has nothing to follow: it stays where it started.
  const rig::Pose blind = FitMotion(f, truth, {&f.front}, no_left_hand, 12, {}, false);
  EXPECT_GT(LimbError2d(f, blind, truth, f.front, kLeftArm), kThrown);
}

TEST(BodyFit, AWrongLabelCannotThrowALimb) {
  const Fixture f = MakeFixture();
  const rig::Pose truth = TruePose(f.rig.skeleton);
  // Halfway up, the left hand's label jumps to a spot out at the side, 30 % of the height
  // from the hand (a shadow or a piece of furniture taken for it), and stays wrong.
  int frame = 0;
  auto wrong_left_hand = [&](FitProblem* p, const rig::Pose&) {
    if (frame++ >= 6) p->views[0].targets[1].pixel += Eigen::Vector2d(0.25, 0.2) * kPxPerM * kHeight;
  };
  const rig::Pose fitted = FitMotion(f, truth, {&f.front}, wrong_left_hand);
  EXPECT_LT(LimbError2d(f, fitted, truth, f.front, kLeftArm), kRecovered);
  // The same labels fitted without the silhouette and the robust loss: the arm is thrown.
  BodyFitter::Options plain;
  plain.label_scale = 100;  // quadratic
  frame = 0;
  const rig::Pose thrown = FitMotion(f, truth, {&f.front}, wrong_left_hand, 12, plain, false);
  EXPECT_GT(LimbError2d(f, thrown, truth, f.front, kLeftArm), kThrown);
}

TEST(BodyFit, TwoViewsRecoverDepth) {
  const Fixture f = MakeFixture();
  rig::Pose truth = TruePose(f.rig.skeleton);
  Set(f.rig.skeleton, &truth, "right_shoulder", {0, 60, -30});  // the right arm reaching forward
  const rig::Pose fitted = FitMotion(f, truth, {&f.front, &f.side}, [](FitProblem*, const rig::Pose&) {});
  EXPECT_LT(LimbError2d(f, fitted, truth, f.front, kLimbs), kRecoveredTwo);
  EXPECT_LT(LimbError2d(f, fitted, truth, f.side, kLimbs), kRecoveredTwo);
}

// A body in profile to one camera: its labels and silhouette hardly tell which way it faces
// (fitted without a wish, from a cold start facing the camera, the pelvis ends about 65
// degrees off). The facing wish (the pipeline's travel direction) turns the pelvis into
// profile while the labels stay fitted.
TEST(BodyFit, FacingTurnsAProfileBodyToItsTravel) {
  const Fixture f = MakeFixture();
  rig::Pose truth = TruePose(f.rig.skeleton);
  truth.local_rotations[0] = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()));  // forward +Z -> +X
  const SilhouetteField field = RenderField(f, truth, f.front);
  FitProblem problem;
  problem.views.push_back({f.front, &field, Labels(f, truth, f.front)});
  problem.facing = Eigen::Vector3d(2, 0, 0);  // travelling along +X (need not be unit)
  problem.facing_weight = 0.05;               // the pipeline's heading_weight
  BodyFitter fitter(f.rig.skeleton, f.rig.limits, f.body, BodyFitter::Options{});
  rig::Pose fitted = rig::RestPose(f.rig.skeleton);
  fitted.root_translation.x() = truth.root_translation.x();
  BodyFitter::Summary summary;
  ASSERT_TRUE(fitter.Solve(problem, &fitted, &summary).ok());
  const Eigen::Vector3d forward = fitted.local_rotations[0] * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::atan2(forward.x(), forward.z()) * 180 / kPi, 90, 20);
  EXPECT_LT(summary.label_rms, 0.03 * kHeight) << "the labels, skeleton units";
}

TEST(BodyFit, BadInputsAreNamed) {
  const Fixture f = MakeFixture();
  BodyFitter fitter(f.rig.skeleton, f.rig.limits, f.body, BodyFitter::Options{});
  rig::Pose pose = rig::RestPose(f.rig.skeleton);
  BodyFitter::Summary summary;
  FitProblem problem;
  problem.views.push_back({f.front, nullptr, {{99, false, Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero(), 1.0}}});
  Status s = fitter.Solve(problem, &pose, &summary);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("joint 99"), std::string::npos) << s.message();
  SilhouetteField broken;
  broken.cols = broken.rows = 4;  // no distances
  problem.views[0] = {f.front, &broken, {}};
  s = fitter.Solve(problem, &pose, &summary);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("silhouette"), std::string::npos) << s.message();
  BodyFitter::Options bad;
  bad.max_iterations = 0;
  EXPECT_FALSE(BodyFitter(f.rig.skeleton, f.rig.limits, f.body, bad).Validate().ok());
  EXPECT_FALSE(BodyFitter(f.rig.skeleton, {}, f.body, BodyFitter::Options{}).Validate().ok());
}

// The cancel flag is polled between iterations: a flag raised on the third poll stops the
// cold solve there (not after its 80 iterations), returns Cancelled and leaves the pose alone;
// the next solve, not cancelled, runs as usual.
TEST(BodyFit, CancelStopsBetweenIterations) {
  const Fixture f = MakeFixture();
  const rig::Pose truth = TruePose(f.rig.skeleton);
  const SilhouetteField field = RenderField(f, truth, f.front);
  FitProblem problem;
  problem.views.push_back({f.front, &field, Labels(f, truth, f.front)});
  int polls = 0;
  bool cancel = true;
  BodyFitter::Options o;
  o.cancelled = [&] { return ++polls >= 3 && cancel; };
  BodyFitter fitter(f.rig.skeleton, f.rig.limits, f.body, o);
  const rig::Pose rest = rig::RestPose(f.rig.skeleton);
  rig::Pose pose = rest;
  BodyFitter::Summary summary;
  const Status s = fitter.Solve(problem, &pose, &summary);
  EXPECT_EQ(s.code(), StatusCode::kCancelled) << s.message();
  EXPECT_EQ(polls, 3);
  EXPECT_EQ(pose.root_translation, rest.root_translation);
  for (size_t j = 0; j < rest.local_rotations.size(); ++j) EXPECT_TRUE(pose.local_rotations[j].isApprox(rest.local_rotations[j])) << j;
  cancel = false;
  pose.root_translation.x() = truth.root_translation.x();
  ASSERT_TRUE(fitter.Solve(problem, &pose, &summary).ok());
  EXPECT_GT(summary.iterations, 3);
  EXPECT_LT(LimbError2d(f, pose, truth, f.front, kLimbs), kRecovered);
}

// The normal equations' gradient is the cost's: every term's Jacobian (labels, inside,
// coverage) against a central difference, on a pose partway to the truth (so that each term
// has residuals) and each term alone.
TEST(BodyFit, AnalyticGradientMatchesTheCost) {
  const Fixture f = MakeFixture();
  const rig::Pose truth = TruePose(f.rig.skeleton);
  const SilhouetteField field = RenderField(f, truth, f.front);
  const rig::Pose at = Between(f.rig.skeleton, truth, 0.7);
  FitProblem problem;
  problem.views.push_back({f.front, &field, Labels(f, truth, f.front)});
  for (int variant = 0; variant < 3; ++variant) {
    BodyFitter::Options o;
    if (variant == 1) o.cover_weight = 0, o.label_weight = 0;
    if (variant == 2) o.inside_weight = 0, o.label_weight = 0;
    BodyFitter fitter(f.rig.skeleton, f.rig.limits, f.body, o);
    const auto g = fitter.GradientCheck(problem, at);
    double norm = 0;
    for (const auto& [analytic, numeric] : g) norm = std::max(norm, std::abs(numeric));
    ASSERT_GT(norm, 1e-6) << "variant " << variant << ": no gradient to check";
    int bad = 0;
    for (size_t q = 0; q < g.size(); ++q) {
      if (std::abs(g[q].first - g[q].second) > 0.05 * std::abs(g[q].second) + 1e-3 * norm) {
        ++bad;
        ADD_FAILURE() << "variant " << variant << " parameter " << q << ": analytic " << g[q].first << ", numeric " << g[q].second;
      }
    }
    EXPECT_EQ(bad, 0);
  }
}

}  // namespace
}  // namespace geomocap::ik
