// BVH export: written and read back by our reader and by assimp, world joint positions equal
// to the clip's forward kinematics (in the file's axes and unit) within 1e-3 of the unit on
// every frame; every rotation order, through gimbal lock without flips; the presets stand the
// subject up; the rest pose is all zeros; bad clips are refused and leave no file.
#include "geomocap/exporters/bvh_writer.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"
#include "test_clips.h"

namespace geomocap::exporters {
namespace {

constexpr double kPi = std::numbers::pi;

using test_clips::Motion;
using test_clips::Vitruvian;
using test_clips::VitruvianMap;

// World positions of every joint (and End Site) by name.
std::map<std::string, Eigen::Vector3d> Positions(const rig::Skeleton& s, const rig::Pose& pose) {
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  EXPECT_TRUE(rig::ComputeWorldTransforms(s, pose, world));
  std::map<std::string, Eigen::Vector3d> out;
  for (size_t j = 0; j < world.size(); ++j) {
    out[s.joints[j].name] = world[j].translation();
    if (s.joints[j].end_site) out[s.joints[j].name + "/end"] = world[j] * *s.joints[j].end_site;
  }
  return out;
}

Eigen::Matrix3d FileRotation(const FileAxes& a) {
  Eigen::Matrix3d m;
  m.col(0) = a.up.cross(a.forward), m.col(1) = a.up, m.col(2) = a.forward;
  return m;
}

// The file read back is the original's export skeleton (export_skeleton.h: the same joints,
// End Sites as leaf joints, by the same names), every joint at the original's world position
// mapped to the file's axes and unit, and every leaf closed by a zero End Site.
void ExpectSameMotion(const rig::Clip& original, const rig::Clip& back, const FileAxes& axes, int offset_frames, double tolerance,
                      BoneNames names = BoneNames::kRig, const rig::BoneMap* map = nullptr) {
  ASSERT_EQ(back.num_frames(), original.num_frames() + offset_frames);
  const ExportSkeleton skeleton = MakeExportSkeleton(original.skeleton, names, map);
  ASSERT_EQ(back.skeleton.num_joints(), skeleton.size());
  for (int j = 0; j < skeleton.size(); ++j) {
    // The file lists them depth first, the export skeleton End Site leaves last: by name.
    const int k = back.skeleton.FindJoint(skeleton.joints[static_cast<size_t>(j)].name);
    ASSERT_GE(k, 0) << skeleton.joints[static_cast<size_t>(j)].name;
    const rig::Joint& joint = back.skeleton.joints[static_cast<size_t>(k)];
    ASSERT_EQ(joint.end_site.has_value(), skeleton.children[static_cast<size_t>(j)].empty()) << joint.name;
    if (joint.end_site) {
      ASSERT_EQ(*joint.end_site, Eigen::Vector3d::Zero()) << joint.name;
    }
  }
  const Eigen::Matrix3d rot = FileRotation(axes);
  for (int f = 0; f < original.num_frames(); ++f) {
    const auto want = test_clips::ExportedPositions(skeleton, original, original.poses[static_cast<size_t>(f)]);
    const auto got = Positions(back.skeleton, back.poses[static_cast<size_t>(f + offset_frames)]);
    for (const auto& [name, p] : want) {
      const Eigen::Vector3d expected = axes.units_per_metre * (rot * p);
      ASSERT_LT((got.at(name) - expected).norm(), tolerance) << "frame " << f << " joint " << name;
    }
  }
}

TEST(BvhWriter, RoundTripsThroughOurReaderInEveryRotationOrder) {
  const rig::RigDefinition rig = Vitruvian();
  const rig::Clip clip = Motion(rig, 60, 3);
  for (const rig::RotationOrder order : {rig::RotationOrder::kXYZ, rig::RotationOrder::kXZY, rig::RotationOrder::kYXZ,
                                         rig::RotationOrder::kYZX, rig::RotationOrder::kZXY, rig::RotationOrder::kZYX}) {
    BvhExportOptions o;
    o.order = order;
    o.names = BoneNames::kRig;
    auto text = FormatBvh(clip, o);
    ASSERT_TRUE(text.ok()) << text.status().message();
    auto back = rig::ParseBvh(*text, "out.bvh");
    ASSERT_TRUE(back.ok()) << back.status().message();
    // 22 joints, the five tips leaf joints closed by zero End Sites.
    EXPECT_EQ(back->clip.skeleton.num_joints(), 22) << rig::RotationOrderName(order);
    EXPECT_EQ(back->channels[0].size(), 6u);
    EXPECT_EQ(back->channels[1].size(), 3u);
    EXPECT_EQ(back->clip.skeleton.joints[1].rotation_order, order);
    EXPECT_NEAR(back->clip.frame_time_s, 1.0 / 30, 1e-8);
    ExpectSameMotion(clip, back->clip, FileAxes{}, 0, 1e-3);
  }
}

TEST(BvhWriter, PresetsAndExplicitAxesStandTheSubjectUpAtRealHeight) {
  const rig::RigDefinition rig = Vitruvian();
  const rig::BoneMap map = VitruvianMap();
  const rig::Clip clip = Motion(rig, 20, 5);
  for (const char* name : {"blender", "unity", "unreal", "mixamo", "three"}) {
    const TargetPreset* preset = FindTargetPreset(name);
    ASSERT_NE(preset, nullptr) << name;
    BvhExportOptions o;
    o.axes = preset->axes;
    o.names = BoneNames::kRig;
    auto text = FormatBvh(clip, o);
    ASSERT_TRUE(text.ok());
    auto back = rig::ParseBvh(*text, "out.bvh");
    ASSERT_TRUE(back.ok()) << back.status().message();
    ExpectSameMotion(clip, back->clip, preset->axes, 0, 1e-3 * preset->axes.units_per_metre);
    // The rest pose's head top, along the preset's up axis, is the subject's height.
    const rig::Pose rest = rig::RestPose(back->clip.skeleton);
    const auto p = Positions(back->clip.skeleton, rest);
    EXPECT_NEAR(p.at("head_top").dot(preset->axes.up), 1.75 * preset->axes.units_per_metre, 1e-6) << name;
  }
  EXPECT_EQ(FindTargetPreset("maya"), nullptr);
  EXPECT_EQ(TargetPresetNames(), "blender, unity, unreal, mixamo, three");
  Eigen::Vector3d axis;
  EXPECT_TRUE(ParseAxis("-Z", &axis));
  EXPECT_EQ(axis, -Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(ParseAxis("Z", &axis));
  EXPECT_FALSE(ParseAxis("+W", &axis));
  // Retarget names by role, none with ': . [' or spaces.
  BvhExportOptions named;
  named.map = &map;
  auto text = FormatBvh(clip, named);
  ASSERT_TRUE(text.ok());
  for (const char* bone : {"ROOT Hips", "JOINT Spine\n", "JOINT Spine1", "JOINT Neck", "JOINT Head", "JOINT HeadTop_End", "JOINT LeftArm",
                           "JOINT LeftForeArm", "JOINT LeftHand", "JOINT LeftHandTip_End", "JOINT LeftUpLeg", "JOINT LeftLeg",
                           "JOINT LeftFoot", "JOINT LeftToe_End", "JOINT RightFoot", "JOINT RightToe_End"}) {
    EXPECT_NE(text->find(bone), std::string::npos) << bone;
  }
  auto named_back = rig::ParseBvh(*text, "named.bvh");
  ASSERT_TRUE(named_back.ok());
  for (const rig::Joint& j : named_back->clip.skeleton.joints) EXPECT_EQ(j.name.find_first_of(":.[ "), std::string::npos) << j.name;
  // rigs/maps/geomocap_bvh.json names every role of such a file (so our clips render and
  // retarget like any other BVH).
  auto ours = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/geomocap_bvh.json");
  ASSERT_TRUE(ours.ok()) << ours.status().message();
  auto resolved = rig::ResolveBoneMap(*ours, named_back->clip.skeleton);
  EXPECT_TRUE(resolved.ok()) << resolved.status().message();
}

TEST(BvhWriter, ThreePresetPlacesTheFigureAlikeWhetherAReaderReplacesOrAddsTheOffset) {
  // three.js's BVHLoader adds a joint's OFFSET to its position channels; the BVH convention (our
  // reader, Blender, assimp) replaces it. With the three preset the root's OFFSET is 0, so both
  // readings put the hips where the clip does; with another preset three.js's reading would put
  // them the hip height too high.
  const rig::RigDefinition rig = Vitruvian();
  const rig::Clip clip = Motion(rig, 20, 5);
  for (const char* name : {"three", "blender"}) {
    const TargetPreset* preset = FindTargetPreset(name);
    BvhExportOptions o;
    ApplyPreset(*preset, &o);
    o.names = BoneNames::kRig;
    auto text = FormatBvh(clip, o);
    ASSERT_TRUE(text.ok());
    auto back = rig::ParseBvh(*text, "out.bvh");
    ASSERT_TRUE(back.ok()) << back.status().message();
    ExpectSameMotion(clip, back->clip, preset->axes, 0, 1e-3);  // the BVH convention
    const double offset = back->clip.skeleton.joints[0].rest_offset.y();
    // Adding the OFFSET to the channels, as three.js does: the root's height in every frame.
    double worst = 0;
    for (int f = 0; f < clip.num_frames(); ++f) {
      const double added = back->clip.poses[static_cast<size_t>(f)].root_translation.y() + offset;
      worst = std::max(worst, std::abs(added - clip.poses[static_cast<size_t>(f)].root_translation.y()));
    }
    if (std::string(name) == "three") {
      EXPECT_EQ(offset, 0);
      EXPECT_LT(worst, 1e-6);
    } else {
      EXPECT_NEAR(offset, 0.9275, 1e-6);
      EXPECT_NEAR(worst, 0.9275, 1e-6);
    }
  }
}

TEST(BvhWriter, RestPoseIsAllZerosAndTheTPoseFrameComesFirst) {
  const rig::RigDefinition rig = Vitruvian();
  rig::Clip clip = Motion(rig, 5, 1);
  BvhExportOptions o;
  o.tpose_first_frame = true;
  auto text = FormatBvh(clip, o);
  ASSERT_TRUE(text.ok());
  auto back = rig::ParseBvh(*text, "out.bvh");
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->clip.num_frames(), 6);
  // Frame 0: the root at its OFFSET (the hip height) and every rotation zero.
  const std::string motion = text->substr(text->find("Frame Time:"));
  const std::string line0 = motion.substr(motion.find('\n') + 1, motion.find('\n', motion.find('\n') + 1) - motion.find('\n') - 1);
  EXPECT_TRUE(line0.starts_with("0.000000 0.927500 0.000000 0.000000 0.000000 0.000000 0.000000")) << line0;
  EXPECT_EQ(line0.find_first_of("123456789", 25), std::string::npos) << line0;
  ExpectSameMotion(clip, back->clip, FileAxes{}, 1, 1e-3);
  // "Frames:" counts the lines.
  EXPECT_NE(text->find("Frames: 6\n"), std::string::npos);
  EXPECT_EQ(std::count(motion.begin(), motion.end(), '\n'), 1 + 6);  // the Frame Time line, then one per frame
}

TEST(BvhWriter, ChannelsStayContinuousThroughGimbalLockInEveryOrder) {
  // One joint swept through its middle axis' +-90 degrees while the others turn: no channel of
  // consecutive frames may jump (no 180-degree flips, no re-split at the lock).
  rig::Skeleton s;
  s.joints.push_back({"root", -1, Eigen::Vector3d(0, 1, 0), rig::RotationOrder::kZXY, std::nullopt});
  s.joints.push_back({"arm", 0, Eigen::Vector3d(0.2, 0, 0), rig::RotationOrder::kZXY, Eigen::Vector3d(0.3, 0, 0)});
  for (const rig::RotationOrder order : {rig::RotationOrder::kXYZ, rig::RotationOrder::kXZY, rig::RotationOrder::kYXZ,
                                         rig::RotationOrder::kYZX, rig::RotationOrder::kZXY, rig::RotationOrder::kZYX}) {
    const std::array<int, 3> ax = rig::RotationAxes(order);
    rig::Clip clip;
    clip.skeleton = s;
    for (int f = 0; f <= 200; ++f) {
      rig::Pose pose = rig::RestPose(s);
      Eigen::Vector3d e;
      e[ax[0]] = 0.3 + 0.004 * f;
      e[ax[1]] = (60 + 0.3 * f) * kPi / 180;  // through 90 degrees at frame 100
      e[ax[2]] = -0.2 + 0.003 * f;
      pose.local_rotations[1] = rig::EulerToQuaternion(e, order);
      clip.poses.push_back(pose);
    }
    BvhExportOptions o;
    o.order = order;
    auto text = FormatBvh(clip, o);
    ASSERT_TRUE(text.ok());
    auto back = rig::ParseBvh(*text, "lock.bvh");
    ASSERT_TRUE(back.ok()) << back.status().message();
    ExpectSameMotion(clip, back->clip, FileAxes{}, 0, 1e-3);
    // The channels: consecutive frames within 10 degrees of each other.
    std::vector<std::vector<double>> rows;
    const std::string motion = text->substr(text->find("Frame Time:"));
    size_t pos = motion.find('\n') + 1;
    while (pos < motion.size()) {
      const size_t end = motion.find('\n', pos);
      std::vector<double> v;
      for (size_t i = pos; i < end;) {
        size_t used = 0;
        v.push_back(std::stod(motion.substr(i, end - i), &used));
        i += used;
      }
      rows.push_back(v);
      pos = end + 1;
    }
    ASSERT_EQ(rows.size(), 201u);
    for (size_t f = 1; f < rows.size(); ++f) {
      for (size_t c = 6; c < rows[f].size(); ++c) {
        ASSERT_LT(std::abs(rows[f][c] - rows[f - 1][c]), 10.0) << rig::RotationOrderName(order) << " frame " << f << " channel " << c;
      }
    }
  }
}

// assimp's BVH importer: joint count, frame count and world positions of every joint at every
// frame equal our FK.
TEST(BvhWriter, AssimpReadsTheSameMotion) {
  const rig::RigDefinition rig = Vitruvian();
  const rig::Clip clip = Motion(rig, 30, 9);
  BvhExportOptions o;
  o.names = BoneNames::kRig;
  o.axes = FindTargetPreset("mixamo")->axes;  // centimetres
  auto text = FormatBvh(clip, o);
  ASSERT_TRUE(text.ok());
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(text->data(), text->size(), 0, "bvh");
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumAnimations, 1u);
  const aiAnimation* anim = scene->mAnimations[0];
  std::map<std::string, const aiNodeAnim*> channels;
  for (unsigned c = 0; c < anim->mNumChannels; ++c) channels[anim->mChannels[c]->mNodeName.C_Str()] = anim->mChannels[c];
  EXPECT_EQ(channels.size(), 22u);  // every written joint is animated
  const Eigen::Matrix3d rot = FileRotation(o.axes);
  for (int f = 0; f < clip.num_frames(); ++f) {
    std::map<std::string, Eigen::Vector3d> want;
    for (const auto& [name, p] : test_clips::ExportedPositions(MakeExportSkeleton(clip.skeleton, o.names, nullptr), clip, clip.poses[static_cast<size_t>(f)])) {
      want[name] = p;
    }
    int compared = 0;
    auto visit = [&](auto&& self, const aiNode* node, const aiMatrix4x4& parent) -> void {
      aiMatrix4x4 local = node->mTransformation;
      if (const auto it = channels.find(node->mName.C_Str()); it != channels.end()) {
        const aiNodeAnim* ch = it->second;
        ASSERT_EQ(ch->mNumRotationKeys, static_cast<unsigned>(clip.num_frames()));
        const aiVector3D p = ch->mNumPositionKeys == ch->mNumRotationKeys ? ch->mPositionKeys[f].mValue
                                                                          : aiVector3D(local.a4, local.b4, local.c4);
        local = aiMatrix4x4(aiVector3D(1, 1, 1), ch->mRotationKeys[f].mValue, p);
      }
      const aiMatrix4x4 world = parent * local;
      if (const auto w = want.find(node->mName.C_Str()); w != want.end()) {
        const Eigen::Vector3d expected = o.axes.units_per_metre * (rot * w->second);
        EXPECT_LT((Eigen::Vector3d(world.a4, world.b4, world.c4) - expected).norm(), 0.1)  // 1 mm in centimetres
            << "frame " << f << " " << node->mName.C_Str();
        ++compared;
      }
      for (unsigned c = 0; c < node->mNumChildren; ++c) self(self, node->mChildren[c], world);
    };
    visit(visit, scene->mRootNode, aiMatrix4x4());
    ASSERT_EQ(compared, 22) << "frame " << f;
  }
}

TEST(BvhWriter, RealClipsRoundTrip) {
  // The committed CMU excerpt always; the full clips of ../shared when present.
  std::vector<std::filesystem::path> files = {test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh"};
  if (!test::SharedDataDir().empty()) {
    for (const char* f : {"mocap/cmu/cmu_01_01.bvh", "mocap/bandai-namco/dataset-1_kick_normal_001.bvh", "mocap/edge-cases/mixamo_test_freebvh.bvh"}) {
      files.push_back(test::SharedDataDir() / f);
    }
  } else {
    std::printf("../shared/data is absent: only the committed excerpt is round-tripped\n");
  }
  for (const auto& path : files) {
    auto in = rig::ReadBvh(path);
    ASSERT_TRUE(in.ok()) << in.status().message();
    BvhExportOptions o;
    o.names = BoneNames::kRig;
    o.order = in->clip.skeleton.joints[0].rotation_order;
    auto text = FormatBvh(in->clip, o);
    ASSERT_TRUE(text.ok()) << path << ": " << text.status().message();
    auto back = rig::ParseBvh(*text, "out.bvh");
    ASSERT_TRUE(back.ok()) << path << ": " << back.status().message();
    // The file's own units (CMU's are about 5.6 cm): 1e-3 of them.
    ExpectSameMotion(in->clip, back->clip, FileAxes{}, 0, 1e-3);
  }
}

TEST(BvhWriter, BadClipsAreRefusedAndLeaveNoFile) {
  const rig::RigDefinition rig = Vitruvian();
  const auto dir = test::MakeTempDir("bvh_writer");
  const auto path = dir / "out.bvh";
  rig::Clip empty;
  empty.skeleton = rig.skeleton;
  Status st = WriteBvh(path, empty, {});
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("no frames"), std::string::npos) << st.message();
  rig::Clip nan = Motion(rig, 3, 1);
  nan.poses[2].root_translation.y() = std::nan("");
  st = WriteBvh(path, nan, {});
  EXPECT_NE(st.message().find("frame 2"), std::string::npos) << st.message();
  rig::Clip duplicate = Motion(rig, 3, 1);
  duplicate.skeleton.joints[3].name = duplicate.skeleton.joints[2].name;
  st = WriteBvh(path, duplicate, {});
  EXPECT_NE(st.message().find("duplicate"), std::string::npos) << st.message();
  BvhExportOptions skew;
  skew.axes.forward = Eigen::Vector3d::UnitY();  // parallel to up
  EXPECT_NE(WriteBvh(path, Motion(rig, 2, 1), skew).message().find("perpendicular"), std::string::npos);
  EXPECT_EQ(test::CountFiles(dir), 0u);
  EXPECT_FALSE(WriteBvh("/nonexistent-dir/out.bvh", Motion(rig, 2, 1), {}).ok());
  ASSERT_TRUE(WriteBvh(path, Motion(rig, 2, 1), {}).ok());
  EXPECT_EQ(test::CountFiles(dir), 1u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::exporters

namespace geomocap::exporters {
namespace {

// A finite value too long for a 64-byte fixed-point buffer (found by tests/fuzz/fuzz_bvh.cc,
// tests/fuzz/regressions/bvh/): it used to be written as the buffer's uninitialised bytes.
TEST(BvhWriter, HugeFiniteValuesAreWrittenInFull) {
  rig::Clip clip = test_clips::Motion(test_clips::Vitruvian(), 2, 3);
  clip.skeleton.joints[1].rest_offset.y() = 1.5e200;
  clip.poses[1].root_translation.x() = -2.5e300;
  auto text = FormatBvh(clip, BvhExportOptions{});
  ASSERT_TRUE(text.ok()) << text.status().message();
  auto read = rig::ParseBvh(*text, "huge.bvh");
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_NEAR(read->clip.skeleton.joints[1].rest_offset.y() / 1.5e200, 1.0, 1e-12);
  EXPECT_NEAR(read->clip.poses[1].root_translation.x() / -2.5e300, 1.0, 1e-12);
}

}  // namespace
}  // namespace geomocap::exporters
