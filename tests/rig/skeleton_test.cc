#include "geomocap/rig/skeleton.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "geomocap/rig/pose.h"
#include "rig/rig_test_util.h"

namespace geomocap::rig {
namespace {

using test::AngleBetween;
using test::kExactTolerance;

// Rotation matrices written out by hand (right-handed, counter-clockwise for positive angles).
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return m;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return m;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}

TEST(EulerToQuaternion, ComposesInListingOrderForAllSixOrders) {
  const Eigen::Vector3d a(0.3, -0.7, 1.1);  // about X, Y, Z
  const Eigen::Matrix3d x = Rx(a.x()), y = Ry(a.y()), z = Rz(a.z());
  const struct {
    RotationOrder order;
    Eigen::Matrix3d expected;
    const char* name;
  } cases[] = {
      {RotationOrder::kXYZ, x * y * z, "XYZ"}, {RotationOrder::kXZY, x * z * y, "XZY"},
      {RotationOrder::kYXZ, y * x * z, "YXZ"}, {RotationOrder::kYZX, y * z * x, "YZX"},
      {RotationOrder::kZXY, z * x * y, "ZXY"}, {RotationOrder::kZYX, z * y * x, "ZYX"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_STREQ(RotationOrderName(c.order), c.name);
    const Eigen::Matrix3d got = EulerToQuaternion(a, c.order).toRotationMatrix();
    EXPECT_LT((got - c.expected).cwiseAbs().maxCoeff(), kExactTolerance);
  }
}

TEST(EulerToQuaternion, NinetyDegreesAboutZThenXMovesYToZ) {
  // R = Rz(90) * Rx(90): Rx takes +Y to +Z, Rz leaves +Z alone.
  const Eigen::Quaterniond q =
      EulerToQuaternion(Eigen::Vector3d(std::numbers::pi / 2, 0, std::numbers::pi / 2), RotationOrder::kZXY);
  EXPECT_LT((q * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), kExactTolerance);
  // +X: Rx leaves it, Rz takes it to +Y.
  EXPECT_LT((q * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), kExactTolerance);
}

Skeleton ThreeJoints() {
  Skeleton s;
  s.joints.resize(3);
  s.joints[0].name = "Hips";
  s.joints[1].name = "Spine";
  s.joints[1].parent = 0;
  s.joints[1].rest_offset = {0, 10, 0};
  s.joints[2].name = "Head";
  s.joints[2].parent = 1;
  s.joints[2].rest_offset = {0, 5, 0};
  s.joints[2].end_site = Eigen::Vector3d(0, 3, 0);
  return s;
}

void ExpectInvalid(const Skeleton& s, std::string_view joint, std::string_view what) {
  const Status status = s.Validate();
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find(joint), std::string::npos) << status.message();
  EXPECT_NE(status.message().find(what), std::string::npos) << status.message();
}

TEST(Skeleton, ValidAndFindJoint) {
  const Skeleton s = ThreeJoints();
  EXPECT_TRUE(s.Validate().ok()) << s.Validate().ToString();
  EXPECT_EQ(s.num_joints(), 3);
  EXPECT_EQ(s.FindJoint("Spine"), 1);
  EXPECT_EQ(s.FindJoint("spine"), -1);
  EXPECT_EQ(s.FindJoint("Tail"), -1);
}

TEST(Skeleton, ValidateRejectsEmptySkeleton) {
  const Status status = Skeleton{}.Validate();
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("no joints"), std::string::npos);
}

TEST(Skeleton, ValidateNamesDuplicateJoint) {
  Skeleton s = ThreeJoints();
  s.joints[2].name = "Spine";
  ExpectInvalid(s, "joint 2 'Spine'", "duplicate name, already used by joint 1");
}

TEST(Skeleton, ValidateNamesEmptyName) {
  Skeleton s = ThreeJoints();
  s.joints[1].name.clear();
  ExpectInvalid(s, "joint 1", "empty name");
}

TEST(Skeleton, ValidateRejectsParentAfterChild) {
  Skeleton s = ThreeJoints();
  s.joints[1].parent = 2;
  ExpectInvalid(s, "joint 1 'Spine'", "topological order");
  s.joints[1].parent = 1;  // itself
  ExpectInvalid(s, "joint 1 'Spine'", "topological order");
  s.joints[1].parent = -7;
  ExpectInvalid(s, "joint 1 'Spine'", "topological order");
}

TEST(Skeleton, ValidateRejectsSecondRootAndNonRootFirst) {
  Skeleton s = ThreeJoints();
  s.joints[2].parent = -1;
  ExpectInvalid(s, "joint 2 'Head'", "second root");
  s = ThreeJoints();
  s.joints[0].parent = 1;
  ExpectInvalid(s, "joint 0 'Hips'", "root must come first");
}

TEST(Skeleton, ValidateRejectsNonFiniteOffsets) {
  Skeleton s = ThreeJoints();
  s.joints[1].rest_offset.y() = std::numeric_limits<double>::quiet_NaN();
  ExpectInvalid(s, "joint 1 'Spine'", "rest offset is not finite");
  s = ThreeJoints();
  s.joints[2].end_site->x() = std::numeric_limits<double>::infinity();
  ExpectInvalid(s, "joint 2 'Head'", "End Site offset is not finite");
}

TEST(Pose, RestPoseIsIdentityAtRootOffset) {
  Skeleton s = ThreeJoints();
  s.joints[0].rest_offset = {1, 2, 3};
  const Pose p = RestPose(s);
  EXPECT_EQ(p.root_translation, Eigen::Vector3d(1, 2, 3));
  ASSERT_EQ(p.local_rotations.size(), 3u);
  for (const auto& q : p.local_rotations) EXPECT_LT(AngleBetween(q, Eigen::Quaterniond::Identity()), kExactTolerance);
  EXPECT_TRUE(p.local_translations.empty());
  EXPECT_TRUE(ValidatePose(s, p).ok());
}

TEST(Pose, ValidatePoseNamesTheJoint) {
  const Skeleton s = ThreeJoints();
  Pose p = RestPose(s);
  p.local_rotations[2].x() = std::numeric_limits<double>::quiet_NaN();
  Status status = ValidatePose(s, p);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("joint 2 'Head': rotation is not finite"), std::string::npos) << status.message();

  p = RestPose(s);
  p.local_rotations[1].coeffs() *= 2.0;
  status = ValidatePose(s, p);
  EXPECT_NE(status.message().find("joint 1 'Spine': rotation is not a unit quaternion"), std::string::npos)
      << status.message();

  p = RestPose(s);
  p.root_translation.z() = std::numeric_limits<double>::infinity();
  status = ValidatePose(s, p);
  EXPECT_NE(status.message().find("joint 0 'Hips': root translation is not finite"), std::string::npos)
      << status.message();

  p = RestPose(s);
  p.local_translations.assign(3, Eigen::Vector3d::Zero());
  p.local_translations[1].x() = std::numeric_limits<double>::quiet_NaN();
  status = ValidatePose(s, p);
  EXPECT_NE(status.message().find("joint 1 'Spine': local translation is not finite"), std::string::npos)
      << status.message();

  p = RestPose(s);
  p.local_translations.assign(2, Eigen::Vector3d::Zero());
  status = ValidatePose(s, p);
  EXPECT_NE(status.message().find("expected 0 or 3"), std::string::npos) << status.message();

  p = RestPose(s);
  p.local_rotations.pop_back();
  status = ValidatePose(s, p);
  EXPECT_NE(status.message().find("pose has 2 rotations, the skeleton 3 joints"), std::string::npos)
      << status.message();
}

TEST(Clip, ValidateNamesFrameAndJoint) {
  Clip clip;
  clip.skeleton = ThreeJoints();
  clip.frame_time_s = 1.0 / 120;
  clip.poses.assign(5, RestPose(clip.skeleton));
  EXPECT_TRUE(clip.Validate().ok());
  EXPECT_EQ(clip.num_frames(), 5);
  EXPECT_NEAR(clip.frame_rate_hz(), 120.0, 1e-9);
  EXPECT_NEAR(clip.duration_s(), 4.0 / 120, 1e-12);

  clip.poses[3].local_rotations[1].w() = std::numeric_limits<double>::quiet_NaN();
  const Status status = clip.Validate();
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("frame 3: joint 1 'Spine': rotation is not finite"), std::string::npos)
      << status.message();

  clip.poses[3] = RestPose(clip.skeleton);
  clip.frame_time_s = 0;
  EXPECT_NE(clip.Validate().message().find("frame time"), std::string::npos);
  clip.frame_time_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(clip.Validate().ok());

  clip.frame_time_s = 0.1;
  clip.skeleton.joints[2].name = "Hips";
  EXPECT_NE(clip.Validate().message().find("duplicate"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::rig
