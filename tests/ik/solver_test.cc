// The 3D solver: Euler angles back from quaternions in every order, a known pose of the
// vitruvian rig (1.75 m) recovered from its own joints and from its extremities alone, limits
// held, and bad targets named.
#include "geomocap/ik/solver.h"

#include <random>

#include <gtest/gtest.h>

#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"

namespace geomocap::ik {
namespace {

constexpr double kPi = std::numbers::pi;

rig::RigDefinition Vitruvian(double height_m) {
  auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
  EXPECT_TRUE(rig.ok()) << rig.status().message();
  for (rig::Joint& j : rig->skeleton.joints) {
    j.rest_offset *= height_m;
    if (j.end_site) *j.end_site *= height_m;
  }
  return *rig;
}

// Random angles inside each joint's limits (shrunk by `spread` toward the middle).
rig::Pose RandomPose(const rig::RigDefinition& rig, std::mt19937& rng, double spread) {
  rig::Pose pose = rig::RestPose(rig.skeleton);
  std::uniform_real_distribution<double> u(0, 1);
  pose.root_translation = Eigen::Vector3d(0.2 * u(rng), 0.9 + 0.1 * u(rng), -0.1 * u(rng));
  for (size_t j = 0; j < rig.skeleton.joints.size(); ++j) {
    Eigen::Vector3d e;
    for (int k = 0; k < 3; ++k) {
      const double lo = rig.limits[j].min_deg[k], hi = rig.limits[j].max_deg[k], mid = (lo + hi) / 2;
      e[k] = (mid + (u(rng) - 0.5) * spread * (hi - lo)) * kPi / 180;
    }
    if (j == 0) e = Eigen::Vector3d(0, (u(rng) - 0.5) * 1.0, 0);
    pose.local_rotations[j] = rig::EulerToQuaternion(e, rig.skeleton.joints[j].rotation_order);
  }
  return pose;
}

std::vector<Eigen::Vector3d> Positions(const rig::Skeleton& s, const rig::Pose& p) {
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  EXPECT_TRUE(rig::ComputeWorldTransforms(s, p, world));
  std::vector<Eigen::Vector3d> out;
  for (const auto& w : world) out.push_back(w.translation());
  return out;
}

void ExpectWithinLimits(const rig::RigDefinition& rig, const rig::Pose& pose, const Solver::Summary& summary) {
  ASSERT_EQ(summary.angles_rad.size(), rig.skeleton.joints.size());
  for (size_t j = 1; j < rig.skeleton.joints.size(); ++j) {
    const Eigen::Vector3d& e = summary.angles_rad[j];
    // The angles are the pose's rotation...
    EXPECT_TRUE(rig::EulerToQuaternion(e, rig.skeleton.joints[j].rotation_order).isApprox(pose.local_rotations[j], 1e-9));
    // ... and within the limits.
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(e[k], rig.limits[j].min_deg[k] * kPi / 180 - 1e-6) << rig.skeleton.joints[j].name << " axis " << k;
      EXPECT_LE(e[k], rig.limits[j].max_deg[k] * kPi / 180 + 1e-6) << rig.skeleton.joints[j].name << " axis " << k;
    }
  }
}

TEST(QuaternionToEuler, InvertsEulerToQuaternionInEveryOrder) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  for (rig::RotationOrder order : {rig::RotationOrder::kXYZ, rig::RotationOrder::kXZY, rig::RotationOrder::kYXZ,
                                   rig::RotationOrder::kYZX, rig::RotationOrder::kZXY, rig::RotationOrder::kZYX}) {
    for (int t = 0; t < 200; ++t) {
      const Eigen::Vector3d e(u(rng), u(rng), u(rng));
      const Eigen::Vector3d back = rig::QuaternionToEuler(rig::EulerToQuaternion(e, order), order, e);
      EXPECT_LT((back - e).norm(), 1e-7) << rig::RotationOrderName(order);
    }
  }
}

TEST(Solver, RecoversAKnownPoseFromItsJointsWithinOneCentimetre) {
  const rig::RigDefinition rig = Vitruvian(1.75);
  std::mt19937 rng(42);
  Solver solver(rig.skeleton, rig.limits, Solver::Options{});
  ASSERT_TRUE(solver.Validate().ok());
  for (int trial = 0; trial < 10; ++trial) {
    const rig::Pose truth = RandomPose(rig, rng, 0.6);
    const std::vector<Eigen::Vector3d> want = Positions(rig.skeleton, truth);
    std::vector<Target> targets;
    for (int j = 0; j < rig.skeleton.num_joints(); ++j) targets.push_back({j, false, want[static_cast<size_t>(j)], 1.0});
    rig::Pose pose = rig::RestPose(rig.skeleton);
    pose.root_translation = Eigen::Vector3d(0, 0.93, 0);
    Solver::Summary summary;
    ASSERT_TRUE(solver.Solve(targets, &pose, &summary).ok());
    const std::vector<Eigen::Vector3d> got = Positions(rig.skeleton, pose);
    double worst = 0;
    for (size_t j = 0; j < got.size(); ++j) worst = std::max(worst, (got[j] - want[j]).norm());
    EXPECT_LT(worst, 0.01) << "trial " << trial << ": " << summary.message;
    ExpectWithinLimits(rig, pose, summary);
  }
}

TEST(Solver, ExtremitiesAloneAreReachedWithinTheLimitsWarmStarted) {
  const rig::RigDefinition rig = Vitruvian(1.75);
  const rig::Skeleton& s = rig.skeleton;
  std::mt19937 rng(7);
  Solver solver(s, rig.limits, Solver::Options{});
  rig::Pose pose = rig::RestPose(s);
  pose.root_translation = Eigen::Vector3d(0, 0.93, 0);
  const char* names[] = {"hips", "head_top", "left_hand_tip", "right_hand_tip", "left_toe", "right_toe"};
  // A motion from one random pose to another, as consecutive video frames are: each solve
  // starts from the previous frame's answer.
  const rig::Pose from = RandomPose(rig, rng, 0.4), to = RandomPose(rig, rng, 0.4);
  for (int frame = 0; frame < 10; ++frame) {
    const double t = frame / 9.0;
    rig::Pose truth = from;
    truth.root_translation = (1 - t) * from.root_translation + t * to.root_translation;
    for (size_t j = 0; j < truth.local_rotations.size(); ++j) truth.local_rotations[j] = from.local_rotations[j].slerp(t, to.local_rotations[j]);
    const std::vector<Eigen::Vector3d> want = Positions(s, truth);
    std::vector<Target> targets;
    for (const char* n : names) {
      const int j = s.FindJoint(n);
      ASSERT_GE(j, 0) << n;
      targets.push_back({j, false, want[static_cast<size_t>(j)], 1.0});
    }
    Solver::Summary summary;
    ASSERT_TRUE(solver.Solve(targets, &pose, &summary).ok());  // warm: the previous frame's pose
    EXPECT_LT(summary.residual, 0.01) << "frame " << frame << ": " << summary.message;
    ExpectWithinLimits(rig, pose, summary);
  }
}

TEST(Solver, FreeAxesAndLocalPointsAsOneCameraSeesThem) {
  // One frontal camera: the targets' depth is unknown (axis weight 0) and left to the priors;
  // the image-plane coordinates are still met. A point above the hips stands for the centre of
  // gravity.
  const rig::RigDefinition rig = Vitruvian(1.75);
  const rig::Skeleton& s = rig.skeleton;
  std::mt19937 rng(11);
  const rig::Pose truth = RandomPose(rig, rng, 0.3);
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  ASSERT_TRUE(rig::ComputeWorldTransforms(s, truth, world));
  std::vector<Target> targets;
  for (const char* n : {"head_top", "left_hand_tip", "right_hand_tip", "left_toe", "right_toe"}) {
    const int j = s.FindJoint(n);
    Target t{j, false, world[static_cast<size_t>(j)].translation() + Eigen::Vector3d(0, 0, 5.0), 1.0};  // a wrong depth
    t.axis_weights = Eigen::Vector3d(1, 1, 0);
    targets.push_back(t);
  }
  Target centre{0, false, world[0] * Eigen::Vector3d(0, 0.035, 0), 0.5};
  centre.local_point = Eigen::Vector3d(0, 0.035, 0);
  targets.push_back(centre);
  Solver solver(s, rig.limits, Solver::Options{});
  rig::Pose pose = rig::RestPose(s);
  pose.root_translation = truth.root_translation;
  Solver::Summary summary;
  ASSERT_TRUE(solver.Solve(targets, &pose, &summary).ok());
  ExpectWithinLimits(rig, pose, summary);
  std::vector<Eigen::Isometry3d> got(s.joints.size());
  ASSERT_TRUE(rig::ComputeWorldTransforms(s, pose, got));
  for (const Target& t : targets) {
    const Eigen::Vector3d p = got[static_cast<size_t>(t.joint)] * t.local_point;
    EXPECT_LT((p - t.position).head<2>().norm(), 0.01) << s.joints[static_cast<size_t>(t.joint)].name;
    // The wrong depth was not followed: the body stays near its warm start's depth.
    EXPECT_LT(std::abs(p.z() - truth.root_translation.z()), 1.0) << s.joints[static_cast<size_t>(t.joint)].name;
  }
  EXPECT_LT(summary.residual, 0.01);  // counted on the weighted axes only
  Target negative = targets[0];
  negative.axis_weights = Eigen::Vector3d(1, -1, 0);
  const std::vector<Target> bad = {negative};
  EXPECT_NE(solver.Solve(bad, &pose, &summary).message().find("axis weights"), std::string::npos);
}

TEST(WithinLimits, EitherEulerTripleInsideTheRangeCounts) {
  rig::JointLimits knee;
  knee.min_deg = Eigen::Vector3d(0, 0, 0), knee.max_deg = Eigen::Vector3d(135, 0, 0);
  const rig::RotationOrder zxy = rig::RotationOrder::kZXY;
  EXPECT_TRUE(WithinLimits(rig::EulerToQuaternion(Eigen::Vector3d(1.2, 0, 0), zxy), zxy, knee));
  EXPECT_FALSE(WithinLimits(rig::EulerToQuaternion(Eigen::Vector3d(-0.2, 0, 0), zxy), zxy, knee));  // hyperextended
  EXPECT_FALSE(WithinLimits(rig::EulerToQuaternion(Eigen::Vector3d(0.5, 0.3, 0), zxy), zxy, knee));  // twisted
  // A shoulder raised past 90 degrees has a second triple (x + 180, 180 - y, z + 180) that
  // a decomposition may return; the rotation is inside when either is.
  rig::JointLimits shoulder;
  shoulder.min_deg = Eigen::Vector3d(-100, -105, -95), shoulder.max_deg = Eigen::Vector3d(100, 30, 180);
  const rig::RotationOrder zyx = rig::RotationOrder::kZYX;
  for (double raise : {0.5, 1.5, 2.5, 3.0}) {
    const Eigen::Quaterniond q = rig::EulerToQuaternion(Eigen::Vector3d(0.2, -0.4, raise), zyx);
    EXPECT_TRUE(WithinLimits(q, zyx, shoulder)) << raise;
  }
  EXPECT_FALSE(WithinLimits(rig::EulerToQuaternion(Eigen::Vector3d(0, 0, -2.0), zyx), zyx, shoulder));
  // Gimbal lock: a wrist (ZXY) flexed 90 degrees, where Y and Z trade off and a decomposition
  // may return Z = -90, outside [-60, 60], for a rotation some split keeps inside.
  rig::JointLimits wrist;
  wrist.min_deg = Eigen::Vector3d(-90, -30, -60), wrist.max_deg = Eigen::Vector3d(90, 30, 60);
  const Eigen::Quaterniond locked = rig::EulerToQuaternion(Eigen::Vector3d(kPi / 2, 0.09, -0.17), zxy);
  EXPECT_TRUE(WithinLimits(locked, zxy, wrist));
  // ... also where only the split with both angles at their bounds is inside.
  EXPECT_TRUE(WithinLimits(rig::EulerToQuaternion(Eigen::Vector3d(kPi / 2, kPi / 6, kPi / 3), zxy), zxy, wrist));
  // Here y + z and z - y both exceed what [-30, 30] and [-60, 60] can add up to.
  EXPECT_FALSE(WithinLimits(rig::EulerToQuaternion(Eigen::Vector3d(kPi / 2, 0.9, 2.5), zxy), zxy, wrist));
}

TEST(Solver, BadTargetsAndOptionsAreNamed) {
  const rig::RigDefinition rig = Vitruvian(1.0);
  Solver solver(rig.skeleton, rig.limits, Solver::Options{});
  rig::Pose pose = rig::RestPose(rig.skeleton);
  Solver::Summary summary;
  std::vector<Target> bad = {{99, false, Eigen::Vector3d::Zero(), 1.0}};
  Status st = solver.Solve(bad, &pose, &summary);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("joint 99"), std::string::npos) << st.message();
  bad = {{0, true, Eigen::Vector3d::Zero(), 1.0}};
  EXPECT_NE(solver.Solve(bad, &pose, &summary).message().find("no End Site"), std::string::npos);
  bad = {{1, false, Eigen::Vector3d(std::nan(""), 0, 0), 1.0}};
  EXPECT_NE(solver.Solve(bad, &pose, &summary).message().find("finite"), std::string::npos);
  Solver::Options o;
  o.max_iterations = 0;
  EXPECT_NE(Solver(rig.skeleton, rig.limits, o).Validate().message().find("max_iterations"), std::string::npos);
  EXPECT_FALSE(Solver(rig.skeleton, {}, Solver::Options{}).Validate().ok());
}

}  // namespace
}  // namespace geomocap::ik
