// Rig files and bone maps: the vitruvian rig, every error path naming its field, and every
// shipped bone map resolving on the real skeleton it was written for.
#include "geomocap/rig/rig_json.h"

#include <gtest/gtest.h>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"

namespace geomocap::rig {
namespace {

std::filesystem::path Rigs() { return test::SourceDir() / "rigs"; }

TEST(RigJson, LoadsTheVitruvianRig) {
  auto rig = LoadRigJson(Rigs() / "vitruvian.json");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  EXPECT_EQ(rig->name, "vitruvian");
  EXPECT_EQ(rig->version, 1);
  const Skeleton& s = rig->skeleton;
  ASSERT_TRUE(s.Validate().ok());
  ASSERT_EQ(rig->limits.size(), s.joints.size());
  EXPECT_EQ(s.joints[0].name, "hips");
  for (const char* name : {"hips", "spine", "chest", "neck", "head", "head_top", "left_shoulder", "left_elbow",
                           "left_wrist", "left_hand_tip", "right_shoulder", "right_elbow", "right_wrist",
                           "right_hand_tip", "left_hip", "left_knee", "left_ankle", "left_toe", "right_hip",
                           "right_knee", "right_ankle", "right_toe"})
    EXPECT_GE(s.FindJoint(name), 0) << name;
  // Offsets are fractions of the height: the head top of the rest pose is at 1.
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  ASSERT_TRUE(ComputeWorldTransforms(s, RestPose(s), world));
  EXPECT_NEAR(world[static_cast<size_t>(s.FindJoint("head_top"))].translation().y(), 1.0, 1e-9);
  // T-pose, the subject's left on +X, symmetric.
  const Eigen::Vector3d l = world[static_cast<size_t>(s.FindJoint("left_hand_tip"))].translation();
  const Eigen::Vector3d r = world[static_cast<size_t>(s.FindJoint("right_hand_tip"))].translation();
  EXPECT_GT(l.x(), 0.4);
  EXPECT_NEAR(l.x(), -r.x(), 1e-12);
  // The knee is a hinge (Table 4.1: 135 degrees).
  const JointLimits& knee = rig->limits[static_cast<size_t>(s.FindJoint("left_knee"))];
  EXPECT_EQ(knee.min_deg.x(), 0);
  EXPECT_EQ(knee.max_deg.x(), 135);
  EXPECT_EQ(knee.min_deg.z(), knee.max_deg.z());
  // Stiffness: 1 unless the file says; the wrists stiffer than the elbows.
  ASSERT_EQ(rig->stiffness.size(), s.joints.size());
  EXPECT_EQ(rig->stiffness[static_cast<size_t>(s.FindJoint("left_elbow"))], 1.0);
  EXPECT_GT(rig->stiffness[static_cast<size_t>(s.FindJoint("left_wrist"))], 1.0);
}

std::string Rig(const std::string& joints) {
  return R"({"version": 1, "name": "t", "joints": [)" + joints + "]}";
}
const std::string kRoot = R"({"name": "root", "parent": null, "offset": [0, 0.5, 0]})";

void ExpectError(const std::string& text, const std::string& fragment) {
  auto r = ParseRigJson(text, "t.json");
  ASSERT_FALSE(r.ok()) << text;
  EXPECT_EQ(r.status().code(), StatusCode::kDataError);
  EXPECT_NE(r.status().message().find("t.json"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find(fragment), std::string::npos) << r.status().message();
}

TEST(RigJson, ErrorsNameTheField) {
  ExpectError("{", "not valid JSON");
  ExpectError(R"({"joints": []})", "version");
  ExpectError(R"({"version": 2, "joints": []})", "version");
  ExpectError(R"({"version": 1, "joints": []})", "joints");
  ExpectError(Rig(R"({"name": "a", "offset": [0, 0, 0]})"), "joints[0] 'a'.parent: missing");
  ExpectError(Rig(kRoot + R"(, {"name": "b", "offset": [0, 1, 0]})"), "joints[1] 'b'.parent: missing");
  ExpectError(Rig(kRoot + R"(, {"name": "b", "parent": "nowhere", "offset": [0, 1, 0]})"), "unknown joint 'nowhere'");
  // A cycle can only be written as a parent listed after its child: reported as unknown.
  ExpectError(Rig(kRoot + R"(, {"name": "b", "parent": "c", "offset": [0, 1, 0]}, {"name": "c", "parent": "b", "offset": [0, 1, 0]})"),
              "'b'.parent: unknown joint 'c'");
  ExpectError(Rig(kRoot + R"(, {"name": "root", "parent": "root", "offset": [0, 1, 0]})"), "duplicate joint name");
  ExpectError(Rig(kRoot + R"(, {"name": "b", "parent": null, "offset": [0, 1, 0]})"), "only the first joint");
  ExpectError(Rig(R"({"name": "a", "parent": null, "offset": [0, "NaN", 0]})"), "'a'.offset[1]: expected a number");
  // JSON cannot spell NaN or infinity; an overflowing literal is rejected by the parser.
  ExpectError(Rig(R"({"name": "a", "parent": null, "offset": [0, 1e999, 0]})"), "not valid JSON");
  ExpectError(Rig(R"({"name": "a", "parent": null, "offset": [0, 0]})"), "'a'.offset: expected an array of 3");
  ExpectError(Rig(R"({"name": "a", "parent": null, "offset": [0, 0, 0], "rotation_order": "ABC"})"), "rotation_order");
  ExpectError(Rig(R"({"name": "a", "parent": null, "offset": [0, 0, 0], "limits_deg": {"x": [10, -10]}})"),
              "limits_deg.x: min > max");
  ExpectError(Rig(R"({"name": "", "parent": null, "offset": [0, 0, 0]})"), "joints[0].name");
  ExpectError(Rig(R"({"name": "a", "parent": null, "offset": [0, 0, 0], "stiffness": -1})"), "'a'.stiffness: must be >= 0");
  ExpectError(Rig(R"({"name": "a", "parent": null, "offset": [0, 0, 0], "stiffness": "x"})"), "'a'.stiffness: expected a number");
  EXPECT_EQ(LoadRigJson("/nonexistent/rig.json").status().code(), StatusCode::kNotFound);
}

TEST(BoneMapJson, ErrorsNameTheRole) {
  auto map = LoadBoneMapJson(Rigs() / "maps" / "cmu.json");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  auto bad = ParseBoneMapJson(R"({"version": 1, "roles": {"hips": "Hips"}})", "m.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("roles.spine: missing"), std::string::npos) << bad.status().message();
  bad = ParseBoneMapJson(R"({"version": 1, "up": "+Q", "roles": {}})", "m.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("up"), std::string::npos);
  // A map resolved on the wrong skeleton names the role and the joint.
  auto vit = LoadRigJson(Rigs() / "vitruvian.json");
  ASSERT_TRUE(vit.ok());
  auto resolved = ResolveBoneMap(*map, vit->skeleton);
  ASSERT_FALSE(resolved.ok());
  EXPECT_NE(resolved.status().message().find("roles.hips"), std::string::npos) << resolved.status().message();
  EXPECT_NE(resolved.status().message().find("'Hips'"), std::string::npos);
  // The vitruvian map resolves on the vitruvian rig.
  auto vmap = LoadBoneMapJson(Rigs() / "maps" / "vitruvian.json");
  ASSERT_TRUE(vmap.ok());
  EXPECT_TRUE(ResolveBoneMap(*vmap, vit->skeleton).ok());
  EXPECT_STREQ(BoneRoleName(BoneRole::kLeftHandTip), "left_hand_tip");
}

TEST(BoneMapJson, ShippedMapsResolveOnTheRealSkeletons) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto mocap = test::SharedDataDir() / "mocap";
  const std::pair<const char*, const char*> cases[] = {
      {"cmu/cmu_01_01.bvh", "cmu"},
      {"cmu/cmu_02_01.bvh", "cmu"},
      {"cmu/cmu_131_01.bvh", "cmu_131"},
      {"cmu/cmu_131_03.bvh", "cmu_131"},
      {"bandai-namco/dataset-1_bow_normal_001.bvh", "bandai_namco"},
      {"bandai-namco/dataset-2_walk_normal_001.bvh", "bandai_namco"},
      {"edge-cases/mixamo_test_freebvh.bvh", "mixamo"},
      {"edge-cases/test_mocapbank.bvh", "biovision19"},
  };
  for (const auto& [file, map_name] : cases) {
    if (!std::filesystem::exists(mocap / file)) {
      ADD_FAILURE() << "missing " << file;
      continue;
    }
    auto bvh = ReadBvh(mocap / file);
    ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
    auto map = LoadBoneMapJson(Rigs() / "maps" / (std::string(map_name) + ".json"));
    ASSERT_TRUE(map.ok()) << map.status().ToString();
    auto r = ResolveBoneMap(*map, bvh->clip.skeleton);
    EXPECT_TRUE(r.ok()) << file << ": " << r.status().ToString();
    if (!r.ok()) continue;
    // Left roles are on left-named joints: no swapped sides.
    for (BoneRole role : {BoneRole::kLeftWrist, BoneRole::kLeftAnkle}) {
      const std::string& name = bvh->clip.skeleton.joints[static_cast<size_t>((*r)[static_cast<size_t>(role)].joint)].name;
      EXPECT_TRUE(name.find("Left") != std::string::npos || name.find("_L") != std::string::npos) << name;
    }
  }
}

}  // namespace
TEST(LimitsJson, SwapsTheNamedJointsAndNamesEveryError) {
  auto rig = LoadRigJson(Rigs() / "vitruvian.json");
  ASSERT_TRUE(rig.ok());
  const int elbow = rig->skeleton.FindJoint("left_elbow"), knee = rig->skeleton.FindJoint("left_knee");
  const JointLimits knee_before = rig->limits[static_cast<size_t>(knee)];
  ASSERT_TRUE(ApplyLimitsJson(R"({"version": 1, "joints": {"left_elbow": {"y": [-120, 0]}}})", "t.json", &*rig).ok());
  EXPECT_EQ(rig->limits[static_cast<size_t>(elbow)].min_deg.y(), -120);
  EXPECT_EQ(rig->limits[static_cast<size_t>(elbow)].max_deg.y(), 0);
  EXPECT_EQ(rig->limits[static_cast<size_t>(elbow)].min_deg.x(), -100);  // an axis not listed stays
  EXPECT_EQ(rig->limits[static_cast<size_t>(knee)].max_deg, knee_before.max_deg);  // a joint not listed stays
  const std::pair<std::string, std::string> bad[] = {
      {"{", "not valid JSON"},
      {R"({"joints": {}})", "version"},
      {R"({"version": 1})", "joints: expected an object"},
      {R"({"version": 1, "joints": {"left_elbw": {"y": [0, 1]}}})", "joints.left_elbw: no such joint in rig 'vitruvian'"},
      {R"({"version": 1, "joints": {"left_elbow": {"w": [0, 1]}}})", "joints.left_elbow.w: unknown axis"},
      {R"({"version": 1, "joints": {"left_elbow": {"y": [10, -10]}}})", "joints.left_elbow.y: min > max"},
      {R"({"version": 1, "joints": {"left_elbow": {"y": [0, 720]}}})", "joints.left_elbow.y: outside [-360, 360]"},
      {R"({"version": 1, "joints": {"left_knee": {"x": [0, 90]}, "left_elbow": {"y": "wide"}}})", "joints.left_elbow.y: expected [min, max]"},
  };
  for (const auto& [text, fragment] : bad) {
    const std::vector<JointLimits> before = rig->limits;
    const Status st = ApplyLimitsJson(text, "t.json", &*rig);
    ASSERT_FALSE(st.ok()) << text;
    EXPECT_NE(st.message().find("t.json"), std::string::npos) << st.message();
    EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
    for (size_t j = 0; j < before.size(); ++j) EXPECT_EQ(rig->limits[j].max_deg, before[j].max_deg) << text;  // unchanged
  }
  EXPECT_EQ(ApplyLimitsJsonFile("/nonexistent/limits.json", &*rig).code(), StatusCode::kNotFound);
}

}  // namespace geomocap::rig
