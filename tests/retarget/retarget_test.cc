// Retargeting: a clip on its own skeleton comes back exactly; T-pose and A-pose targets (by
// rest rotations, as a glTF avatar has them, or by offsets, as a BVH has them) give the same
// world arm directions; the root's travel scales with the hip height; automatic bone maps
// find every role on the shipped skeletons and agree with the hand-written maps; bad inputs
// get errors naming them.
#include "geomocap/retarget/retarget.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/evaluation/retarget_eval.h"
#include "geomocap/pipeline/retarget_files.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"
#include "exporters/test_clips.h"

namespace geomocap::retarget {
namespace {

using R = rig::BoneRole;
constexpr double kPi = std::numbers::pi;

using exporters::test_clips::Vitruvian;
using exporters::test_clips::VitruvianMap;

// Every joint swinging through most of its limits, the root walking and turning.
rig::Clip Motion(const rig::RigDefinition& rig, int frames) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::vector<Eigen::Vector3d> phase(rig.skeleton.joints.size());
  for (auto& p : phase) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  rig::Clip clip;
  clip.skeleton = rig.skeleton;
  for (int f = 0; f < frames; ++f) {
    rig::Pose pose = rig::RestPose(rig.skeleton);
    pose.root_translation = Eigen::Vector3d(0.1 * std::sin(0.1 * f), 0.93 + 0.05 * std::sin(0.2 * f), 0.02 * f);
    for (size_t j = 0; j < rig.skeleton.joints.size(); ++j) {
      Eigen::Vector3d e;
      for (int k = 0; k < 3; ++k) {
        const double lo = rig.limits[j].min_deg[k], hi = rig.limits[j].max_deg[k];
        e[k] = ((lo + hi) / 2 + 0.45 * (hi - lo) * std::sin(0.07 * f + phase[j][k])) * kPi / 180;
      }
      if (j == 0) e = Eigen::Vector3d(0.1 * std::sin(0.05 * f), 0.03 * f, 0);
      pose.local_rotations[j] = rig::EulerToQuaternion(e, rig.skeleton.joints[j].rotation_order);
    }
    clip.poses.push_back(pose);
  }
  return clip;
}

std::vector<Eigen::Isometry3d> World(const rig::Skeleton& s, const rig::Pose& p) {
  std::vector<Eigen::Isometry3d> w(s.joints.size());
  EXPECT_TRUE(rig::ComputeWorldTransforms(s, p, w));
  return w;
}


TEST(Retarget, OntoItsOwnSkeletonReproducesTheClip) {
  const rig::RigDefinition rig = Vitruvian();
  const rig::Clip clip = Motion(rig, 60);
  auto c = MakeCharacter(rig.skeleton, {}, VitruvianMap());
  ASSERT_TRUE(c.ok()) << c.status().message();
  auto out = RetargetClip(clip, *c, *c);
  ASSERT_TRUE(out.ok()) << out.status().message();
  ASSERT_EQ(out->num_frames(), clip.num_frames());
  for (int f = 0; f < clip.num_frames(); ++f) {
    const auto a = World(clip.skeleton, clip.poses[static_cast<size_t>(f)]);
    const auto b = World(out->skeleton, out->poses[static_cast<size_t>(f)]);
    for (size_t j = 0; j < a.size(); ++j) ASSERT_LT((a[j].translation() - b[j].translation()).norm(), 1e-9) << "frame " << f << " joint " << j;
  }
}

TEST(Retarget, RealClipOntoItsOwnSkeletonWithAnAutomaticMapReproducesIt) {
  // CMU: clavicles and fingers have no role; they follow their same-name joints.
  auto bvh = rig::ReadBvh(test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh");
  ASSERT_TRUE(bvh.ok());
  auto map = AutoBoneMap(bvh->clip.skeleton);
  ASSERT_TRUE(map.ok()) << map.status().message();
  auto c = MakeCharacter(bvh->clip.skeleton, {}, *map);
  ASSERT_TRUE(c.ok()) << c.status().message();
  auto out = RetargetClip(bvh->clip, *c, *c);
  ASSERT_TRUE(out.ok()) << out.status().message();
  for (int f = 0; f < bvh->clip.num_frames(); ++f) {
    const auto a = World(bvh->clip.skeleton, bvh->clip.poses[static_cast<size_t>(f)]);
    const auto b = World(out->skeleton, out->poses[static_cast<size_t>(f)]);
    for (size_t j = 0; j < a.size(); ++j) ASSERT_LT((a[j].translation() - b[j].translation()).norm(), 1e-9) << "frame " << f << " joint " << j;
  }
}

// The arms' bone directions in the world, by role.
std::vector<Eigen::Vector3d> ArmDirections(const Character& c, const rig::Pose& p) {
  const auto w = World(c.skeleton, p);
  std::vector<Eigen::Vector3d> out;
  for (auto [a, b] : {std::pair{R::kLeftShoulder, R::kLeftElbow}, {R::kLeftElbow, R::kLeftWrist}, {R::kRightShoulder, R::kRightElbow},
                      {R::kRightElbow, R::kRightWrist}, {R::kLeftHip, R::kLeftKnee}, {R::kRightKnee, R::kRightAnkle}}) {
    out.push_back((RolePosition(c, w, b) - RolePosition(c, w, a)).normalized());
  }
  return out;
}

TEST(Retarget, APoseAndTPoseTargetsGetTheSameWorldArmDirections) {
  const rig::RigDefinition rig = Vitruvian();
  const rig::BoneMap map = VitruvianMap();
  const rig::Clip clip = Motion(rig, 40);
  auto source = MakeCharacter(rig.skeleton, {}, map);
  ASSERT_TRUE(source.ok());
  const int ls = source->roles[static_cast<size_t>(R::kLeftShoulder)].joint;
  const int rs = source->roles[static_cast<size_t>(R::kRightShoulder)].joint;
  // A-pose by rest rotations (a glTF avatar's bind pose): the arms 45 degrees down.
  rig::Pose a_rest = rig::RestPose(rig.skeleton);
  a_rest.local_rotations[static_cast<size_t>(ls)] = Eigen::AngleAxisd(-kPi / 4, Eigen::Vector3d::UnitZ());
  a_rest.local_rotations[static_cast<size_t>(rs)] = Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ());
  auto a_by_rotation = MakeCharacter(rig.skeleton, a_rest, map);
  ASSERT_TRUE(a_by_rotation.ok());
  // A-pose by offsets (a BVH drawn in A-pose): every offset below the shoulders turned down.
  rig::Skeleton a_skeleton = rig.skeleton;
  for (size_t j = 0; j < a_skeleton.joints.size(); ++j) {
    for (int p = a_skeleton.joints[j].parent; p >= 0; p = a_skeleton.joints[static_cast<size_t>(p)].parent) {
      if (p == ls || p == rs) {
        const Eigen::AngleAxisd down(p == ls ? -kPi / 4 : kPi / 4, Eigen::Vector3d::UnitZ());
        a_skeleton.joints[j].rest_offset = down * a_skeleton.joints[j].rest_offset;
        if (a_skeleton.joints[j].end_site) *a_skeleton.joints[j].end_site = down * *a_skeleton.joints[j].end_site;
        break;
      }
    }
  }
  auto a_by_offset = MakeCharacter(a_skeleton, {}, map);
  ASSERT_TRUE(a_by_offset.ok());
  // Sanity: the A-pose's rest arm really points elsewhere than the T-pose's.
  EXPECT_LT(ArmDirections(*source, rig::RestPose(rig.skeleton))[0].dot(ArmDirections(*a_by_offset, rig::RestPose(a_skeleton))[0]), 0.8);
  for (const Character* target : {&*a_by_rotation, &*a_by_offset}) {
    auto out = RetargetClip(clip, *source, *target);
    ASSERT_TRUE(out.ok()) << out.status().message();
    for (int f = 0; f < clip.num_frames(); ++f) {
      const auto want = ArmDirections(*source, clip.poses[static_cast<size_t>(f)]);
      const auto got = ArmDirections(*target, out->poses[static_cast<size_t>(f)]);
      for (size_t k = 0; k < want.size(); ++k) ASSERT_GT(want[k].dot(got[k]), 1 - 1e-9) << "frame " << f << " bone " << k;
    }
  }
}

TEST(Retarget, RootTravelScalesWithHipHeightAndKeepsTheGround) {
  const rig::RigDefinition rig = Vitruvian();
  const rig::BoneMap map = VitruvianMap();
  const rig::Clip clip = Motion(rig, 30);
  auto source = MakeCharacter(rig.skeleton, {}, map);
  ASSERT_TRUE(source.ok());
  rig::Skeleton small = rig.skeleton;
  for (rig::Joint& j : small.joints) {
    j.rest_offset *= 0.5;
    if (j.end_site) *j.end_site *= 0.5;
  }
  auto target = MakeCharacter(small, {}, map);
  ASSERT_TRUE(target.ok());
  EXPECT_NEAR(HipHeight(*target), 0.5 * HipHeight(*source), 1e-12);
  auto out = RetargetClip(clip, *source, *target);
  ASSERT_TRUE(out.ok());
  // Half the size: every joint exactly at half the source's position (the ground at y = 0).
  for (int f = 0; f < clip.num_frames(); ++f) {
    const auto a = World(clip.skeleton, clip.poses[static_cast<size_t>(f)]);
    const auto b = World(small, out->poses[static_cast<size_t>(f)]);
    for (size_t j = 0; j < a.size(); ++j) ASSERT_LT((0.5 * a[j].translation() - b[j].translation()).norm(), 1e-9) << f << " " << j;
  }
  auto unscaled = RetargetClip(clip, *source, *target, {.scale_root_motion = false});
  ASSERT_TRUE(unscaled.ok());
  const Eigen::Vector3d travel = clip.poses.back().root_translation - clip.poses.front().root_translation;
  const Eigen::Vector3d got = unscaled->poses.back().root_translation - unscaled->poses.front().root_translation;
  EXPECT_LT((travel - got).norm(), 1e-9);
}

// A clip whose feet slide on the floor while the body sways: every frame is a contact. Foot
// locking pins each toe where its contact began (within float noise where the leg reaches),
// and the evaluation sees the slide go; a clip on itself keeps every end effector; no flips.
TEST(FootLock, PinsTheToesDuringContactsAndTheEvaluationSeesIt) {
  const rig::RigDefinition rig = Vitruvian();
  const rig::BoneMap map = VitruvianMap();
  auto c = MakeCharacter(rig.skeleton, {}, map);
  ASSERT_TRUE(c.ok());
  rig::Clip sliding;
  sliding.skeleton = rig.skeleton;
  const double hip_y = rig::RestPose(rig.skeleton).root_translation.y();
  for (int f = 0; f < 40; ++f) {
    rig::Pose p = rig::RestPose(rig.skeleton);
    // The whole body glides 0.1 m/s to the side and dips: the toes slide, slowly enough to count as contacts.
    p.root_translation = Eigen::Vector3d(0.1 * f / 30.0, hip_y - 0.03 - 0.02 * std::sin(0.2 * f), 0);
    sliding.poses.push_back(p);
  }
  const auto contacts = DetectFootContacts(sliding, *c);
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_EQ(contacts[0].begin, 0);
  EXPECT_EQ(contacts[0].end, 40);
  auto before = pipeline::EvaluateRetarget(sliding, *c, sliding, *c);
  ASSERT_TRUE(before.ok());
  EXPECT_EQ(before->contacts, 2);
  EXPECT_NEAR(before->target_slide_median_cm, 100 * 0.1 * 39 / 30.0, 0.5);  // 13 cm: the glide
  EXPECT_NEAR(before->effector_max_pct, 0, 1e-9);
  rig::Clip locked = sliding;
  LockContacts(contacts, *c, {}, &locked);
  auto after = pipeline::EvaluateRetarget(sliding, *c, locked, *c);
  ASSERT_TRUE(after.ok());
  std::printf("foot slide per contact: %.2f cm -> %.2f cm (max %.2f)\n", before->target_slide_median_cm, after->target_slide_median_cm,
              after->target_slide_max_cm);
  EXPECT_LT(after->target_slide_max_cm, 0.1);
  EXPECT_EQ(after->flipped_frames_share, 0);
  // The legs did the work: the hips still glide.
  EXPECT_NEAR(locked.poses.back().root_translation.x(), sliding.poses.back().root_translation.x(), 1e-12);
  for (const rig::Pose& p : locked.poses) ASSERT_TRUE(rig::ValidatePose(rig.skeleton, p).ok());
}

// Hands on request: a hand held still while the body sways is pinned where it was; without
// the option the hands are left alone.
TEST(HandLock, PinsAHandHeldStill) {
  const rig::RigDefinition rig = Vitruvian();
  auto c = MakeCharacter(rig.skeleton, {}, VitruvianMap());
  ASSERT_TRUE(c.ok());
  // A body swaying 5 cm at 0.3 rad a frame: its hands move with it, never still for 4 frames.
  // The elbows bent 60 degrees: a straight arm could not reach a pin beside it.
  rig::Clip source;
  source.skeleton = rig.skeleton;
  rig::Pose rest = rig::RestPose(rig.skeleton);
  for (R elbow : {R::kLeftElbow, R::kRightElbow}) {
    rest.local_rotations[static_cast<size_t>(c->roles[static_cast<size_t>(elbow)].joint)] = Eigen::AngleAxisd(kPi / 3, Eigen::Vector3d::UnitY());
  }
  for (int f = 0; f < 30; ++f) {
    rig::Pose p = rest;
    p.root_translation += Eigen::Vector3d(0, 0, 0.05 * std::sin(0.3 * f));
    source.poses.push_back(p);
  }
  EXPECT_TRUE(DetectHandContacts(source, *c).empty());
  // A body standing still: both hands held, the whole clip long.
  rig::Clip still;
  still.skeleton = rig.skeleton;
  for (int f = 0; f < 30; ++f) still.poses.push_back(rest);
  const auto all = DetectHandContacts(still, *c);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_TRUE(all[0].hand);
  // Those contacts locked onto the swaying clip (as if its hands were on a rail): the hand tips
  // stay where they began.
  rig::Clip locked = source;
  LockContacts(all, *c, {}, &locked);
  const int tip = c->roles[static_cast<size_t>(R::kLeftHandTip)].joint;
  const bool tip_end = c->roles[static_cast<size_t>(R::kLeftHandTip)].end_site;
  auto tip_at = [&](const rig::Pose& p) {
    const auto w = World(rig.skeleton, p);
    return tip_end ? Eigen::Vector3d(w[static_cast<size_t>(tip)] * *rig.skeleton.joints[static_cast<size_t>(tip)].end_site)
                   : Eigen::Vector3d(w[static_cast<size_t>(tip)].translation());
  };
  const Eigen::Vector3d pin = tip_at(locked.poses.front());
  double drift = 0, free_drift = 0;
  for (int f = 0; f < 30; ++f) {
    drift = std::max(drift, (tip_at(locked.poses[static_cast<size_t>(f)]) - pin).norm());
    free_drift = std::max(free_drift, (tip_at(source.poses[static_cast<size_t>(f)]) - pin).norm());
  }
  std::printf("hand tip drift: %.1f mm free, %.3f mm locked\n", 1000 * free_drift, 1000 * drift);
  EXPECT_GT(free_drift, 0.03);
  EXPECT_LT(drift, 1e-3);
}

TEST(RetargetEval, RealClipsKeepTheirShapeWithoutFlips) {
  auto bvh = rig::ReadBvh(test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh");
  ASSERT_TRUE(bvh.ok());
  auto map = AutoBoneMap(bvh->clip.skeleton);
  ASSERT_TRUE(map.ok());
  auto source = MakeCharacter(bvh->clip.skeleton, {}, *map);
  ASSERT_TRUE(source.ok());
  auto target = MakeCharacter(Vitruvian().skeleton, {}, VitruvianMap());
  ASSERT_TRUE(target.ok());
  auto out = RetargetClip(bvh->clip, *source, *target);
  ASSERT_TRUE(out.ok());
  auto e = pipeline::EvaluateRetarget(bvh->clip, *source, *out, *target);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->flipped_frames_share, 0);
  // The vitruvian body's proportions are not CMU's, nor are its tips (CMU's head top is a
  // short End Site, its hand tips the fingers' ends): end effectors about 11 % of the height
  // apart (measured; two CMU subjects are 4 % apart, docs/ACCURACY.md).
  EXPECT_LT(e->effector_median_pct, 15);
  auto wrong = pipeline::EvaluateRetarget(bvh->clip, *source, rig::Clip{}, *target);
  EXPECT_FALSE(wrong.ok());
}

// A target spine of one more joint than the source's: the chest's bend is shared by the extra
// joint and the chest, half each, and the chest still faces where the source's does.
TEST(Retarget, ALongerSpineSharesTheBend) {
  const rig::RigDefinition rig = Vitruvian();
  const rig::BoneMap map = VitruvianMap();
  auto source = MakeCharacter(rig.skeleton, {}, map);
  ASSERT_TRUE(source.ok());
  const int spine = source->roles[static_cast<size_t>(R::kSpine)].joint, chest = source->roles[static_cast<size_t>(R::kChest)].joint;
  ASSERT_EQ(rig.skeleton.joints[static_cast<size_t>(chest)].parent, spine);
  // The target: an extra joint halfway between spine and chest (indices after it shift by one).
  rig::Skeleton longer;
  for (size_t j = 0; j < rig.skeleton.joints.size(); ++j) {
    rig::Joint joint = rig.skeleton.joints[j];
    const auto shift = [&](int k) { return k > spine ? k + 1 : k; };
    joint.parent = joint.parent < 0 ? -1 : shift(joint.parent);
    if (static_cast<int>(j) == chest) {
      rig::Joint extra = joint;
      extra.name = "spine_extra";
      extra.rest_offset = 0.5 * joint.rest_offset;
      longer.joints.push_back(extra);
      joint.parent = spine + 1;
      joint.rest_offset = 0.5 * rig.skeleton.joints[j].rest_offset;
    }
    longer.joints.push_back(joint);
  }
  ASSERT_TRUE(longer.Validate().ok()) << longer.Validate().message();
  auto target = MakeCharacter(longer, {}, map);
  ASSERT_TRUE(target.ok()) << target.status().message();
  rig::Clip clip;
  clip.skeleton = rig.skeleton;
  rig::Pose bent = rig::RestPose(rig.skeleton);
  bent.local_rotations[static_cast<size_t>(chest)] = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX());
  clip.poses = {rig::RestPose(rig.skeleton), bent};
  auto out = RetargetClip(clip, *source, *target);
  ASSERT_TRUE(out.ok()) << out.status().message();
  const rig::Pose& p = out->poses[1];
  const int extra_t = longer.FindJoint("spine_extra"), chest_t = target->roles[static_cast<size_t>(R::kChest)].joint;
  EXPECT_NEAR(Eigen::AngleAxisd(p.local_rotations[static_cast<size_t>(extra_t)]).angle(), 0.35, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(p.local_rotations[static_cast<size_t>(chest_t)]).angle(), 0.35, 1e-9);
  const auto ws = World(rig.skeleton, bent), wt = World(longer, p);
  EXPECT_TRUE(Eigen::Quaterniond(ws[static_cast<size_t>(chest)].rotation()).isApprox(Eigen::Quaterniond(wt[static_cast<size_t>(chest_t)].rotation()), 1e-9));
}

// The joints a bone map resolves each role to.
std::vector<std::pair<int, bool>> Resolved(const rig::BoneMap& map, const rig::Skeleton& s) {
  auto r = rig::ResolveBoneMap(map, s);
  EXPECT_TRUE(r.ok()) << r.status().message();
  std::vector<std::pair<int, bool>> out;
  if (r.ok()) {
    for (const auto& p : *r) out.emplace_back(p.joint, p.end_site);
  }
  return out;
}

TEST(AutoBoneMap, AgreesWithTheHandWrittenMapsOnEveryMajorBone) {
  struct Case {
    std::filesystem::path file;
    std::string map;
  };
  std::vector<Case> cases = {{test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh", "cmu_131.json"}};
  const std::filesystem::path shared = test::SharedDataDir();
  if (!shared.empty()) {
    cases.push_back({shared / "mocap/cmu/cmu_01_01.bvh", "cmu.json"});
    cases.push_back({shared / "mocap/bandai-namco/dataset-1_kick_normal_001.bvh", "bandai_namco.json"});
    cases.push_back({shared / "mocap/edge-cases/mixamo_test_freebvh.bvh", "mixamo.json"});
  } else {
    std::printf("../shared/data is absent: the automatic map is checked on the committed CMU excerpt only\n");
  }
  // The bones retargeting turns; the tips and the spine's split may differ between two
  // reasonable maps (a finger's end, which of three spine joints is "chest").
  const R major[] = {R::kHips, R::kNeck, R::kHead, R::kLeftShoulder, R::kLeftElbow, R::kLeftWrist, R::kRightShoulder, R::kRightElbow,
                     R::kRightWrist, R::kLeftHip, R::kLeftKnee, R::kLeftAnkle, R::kRightHip, R::kRightKnee, R::kRightAnkle};
  for (const Case& c : cases) {
    auto bvh = rig::ReadBvh(c.file);
    ASSERT_TRUE(bvh.ok()) << bvh.status().message();
    auto automatic = AutoBoneMap(bvh->clip.skeleton);
    ASSERT_TRUE(automatic.ok()) << c.file << ": " << automatic.status().message();
    auto written = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps" / c.map);
    ASSERT_TRUE(written.ok()) << written.status().message();
    const auto a = Resolved(*automatic, bvh->clip.skeleton), w = Resolved(*written, bvh->clip.skeleton);
    ASSERT_EQ(a.size(), w.size());
    for (R r : major) {
      EXPECT_EQ(a[static_cast<size_t>(r)].first, w[static_cast<size_t>(r)].first)
          << c.file.filename() << " " << rig::BoneRoleName(r) << ": auto " << bvh->clip.skeleton.joints[static_cast<size_t>(a[static_cast<size_t>(r)].first)].name;
    }
  }
}

TEST(AutoBoneMap, FindsEveryRoleOnTheShippedAvatarsAndOurOwnFiles) {
  std::vector<std::filesystem::path> files;
  // Our own GLB export: the retarget names.
  const auto dir = test::MakeTempDir("automap");
  const rig::RigDefinition rig = Vitruvian();
  const rig::BoneMap vmap = VitruvianMap();
  exporters::GltfExportOptions o;
  o.map = &vmap;
  ASSERT_TRUE(exporters::WriteGltf(dir / "ours.glb", Motion(rig, 3), o).ok());
  files.push_back(dir / "ours.glb");
  const std::filesystem::path shared = test::SharedDataDir();
  if (!shared.empty()) {
    for (const char* f : {"avatars/khronos/CesiumMan/CesiumMan.glb", "avatars/khronos/RiggedFigure/RiggedFigure.glb",
                          "avatars/robot-expressive/RobotExpressive.glb"}) {
      files.push_back(shared / f);
    }
  } else {
    std::printf("../shared/data is absent: only our own GLB is mapped\n");
  }
  for (const auto& f : files) {
    auto g = exporters::ReadGltfClip(f);
    ASSERT_TRUE(g.ok()) << g.status().message();
    auto map = AutoBoneMap(g->clip.skeleton);
    ASSERT_TRUE(map.ok()) << f << ": " << map.status().message();
    auto c = MakeCharacter(g->clip.skeleton, g->rest, *map);
    ASSERT_TRUE(c.ok()) << f << ": " << c.status().message();
    // Left is left: the left shoulder on the subject's left of the right one (canonical +X
    // is the subject's left, so along the hips' left-right axis from right to left).
    const auto w = World(c->skeleton, c->rest);
    const Eigen::Vector3d across = RolePosition(*c, w, R::kLeftShoulder) - RolePosition(*c, w, R::kRightShoulder);
    const Eigen::Vector3d hips = RolePosition(*c, w, R::kLeftHip) - RolePosition(*c, w, R::kRightHip);
    EXPECT_GT(across.dot(hips), 0) << f;
  }
  std::filesystem::remove_all(dir);
}

TEST(RetargetFiles, FbxAndColladaClipsThroughAssimp) {
  if (test::SharedDataDir().empty()) GTEST_SKIP() << "../shared/data is absent: the ProAnimationBank FBX and DAE files are there";
  const auto pab = test::SharedDataDir() / "avatars/ozz-proanimationbank";
  const auto dir = test::MakeTempDir("retarget_fbx");
  auto cesium = pipeline::LoadCharacterFile(test::SharedDataDir() / "avatars/khronos/CesiumMan/CesiumMan.glb", "auto");
  ASSERT_TRUE(cesium.ok()) << cesium.status().message();
  // The skinned FBX character as a target (its automatic map finds every role), and the
  // walk in both formats as sources (the DAE's is a longer take: 58 frames to the FBX's 41).
  auto skeleton = pipeline::LoadCharacterFile(pab / "fbx/skeleton.fbx", "auto");
  ASSERT_TRUE(skeleton.ok()) << skeleton.status().message();
  EXPECT_FALSE(skeleton->animated);
  for (const char* clip : {"fbx/walk.fbx", "dae/walk.dae"}) {
    auto source = pipeline::LoadCharacterFile(pab / clip, "auto");
    ASSERT_TRUE(source.ok()) << source.status().message();
    ASSERT_TRUE(source->animated) << clip;
    EXPECT_NEAR(source->clip.frame_rate_hz(), 30, 0.01) << clip;
    rig::Clip out;
    ASSERT_TRUE(pipeline::WriteRetargeted(*source, *cesium, dir / "walk.glb", {}, &out).ok()) << clip;
    auto e = pipeline::EvaluateRetarget(source->clip, source->character, out, cesium->character);
    ASSERT_TRUE(e.ok());
    EXPECT_EQ(e->flipped_frames_share, 0) << clip;
    EXPECT_LT(e->effector_median_pct, 12) << clip;  // measured 7.4-7.8 % (CesiumMan's proportions and missing tips)
    ASSERT_TRUE(pipeline::WriteRetargeted(*source, *skeleton, dir / "walk.bvh", {}).ok()) << clip;
  }
  std::filesystem::remove_all(dir);
}

TEST(RetargetFiles, VrmHumanoidsMapThemselves) {
  if (test::SharedDataDir().empty()) GTEST_SKIP() << "../shared/data is absent: the VRM samples are there";
  const auto vrm = test::SharedDataDir() / "avatars/vrm";
  // A VRM avatar without a skin (the humanoid's nodes are its skeleton), one with 53 bones,
  // and a VRM Animation: each maps itself from its VRMC_vrm humanoid, every role found.
  for (const char* f : {"VRMC_vrm_expressions_isBinary_Overrides.vrm", "VRMC_materials_mtoon_UV_Animation_Test.vrm", "three-vrm_test.vrma"}) {
    auto c = pipeline::LoadCharacterFile(vrm / f, "auto");
    ASSERT_TRUE(c.ok()) << f << ": " << c.status().message();
    ASSERT_TRUE(c->gltf.has_value());
    EXPECT_GE(c->gltf->humanoid.size(), 22u) << f;
    EXPECT_EQ(c->character.skeleton.joints[static_cast<size_t>(c->character.roles[static_cast<size_t>(R::kHips)].joint)].name.find("ips") !=
                  std::string::npos,
              true)
        << f;
  }
  auto clip = pipeline::LoadCharacterFile(vrm / "three-vrm_test.vrma", "auto");
  auto avatar = pipeline::LoadCharacterFile(vrm / "VRMC_vrm_expressions_isBinary_Overrides.vrm", "auto");
  ASSERT_TRUE(clip.ok() && avatar.ok());
  ASSERT_TRUE(clip->animated);
  const auto dir = test::MakeTempDir("retarget_vrm");
  rig::Clip out;
  ASSERT_TRUE(pipeline::WriteRetargeted(*clip, *avatar, dir / "out.glb", {}, &out).ok());
  auto e = pipeline::EvaluateRetarget(clip->clip, clip->character, out, avatar->character);
  ASSERT_TRUE(e.ok());
  // The sample animation has 7 keys half a second apart, some bones turning more than 90
  // degrees between two: the clip's own flips (it on itself), which the retargeting must
  // not add to.
  auto own = pipeline::EvaluateRetarget(clip->clip, clip->character, clip->clip, clip->character);
  ASSERT_TRUE(own.ok());
  EXPECT_LE(e->flipped_frames_share, own->flipped_frames_share);
  std::filesystem::remove_all(dir);
}

TEST(BoneMaps, TheShippedMapsForTheSharedAvatarsResolve) {
  if (test::SharedDataDir().empty()) GTEST_SKIP() << "../shared/data is absent: the avatars are there";
  const auto avatars = test::SharedDataDir() / "avatars";
  for (const auto& [file, map] : {std::pair{"khronos/CesiumMan/CesiumMan.glb", "khronos_figure"}, {"khronos/RiggedFigure/RiggedFigure.glb", "khronos_figure"},
                                  {"robot-expressive/RobotExpressive.glb", "robot_expressive"},
                                  {"ozz-proanimationbank/fbx/skeleton.fbx", "proanimationbank"},
                                  {"ozz-proanimationbank/fbx/walk.fbx", "proanimationbank"}, {"ozz-proanimationbank/dae/walk.dae", "proanimationbank"},
                                  {"vrm/three-vrm_test.vrma", "vrm_humanoid"}}) {
    const auto path = test::SourceDir() / "rigs/maps" / (std::string(map) + ".json");
    auto mapped = pipeline::LoadCharacterFile(avatars / file, path.string());
    ASSERT_TRUE(mapped.ok()) << file << ": " << mapped.status().message();
    auto automatic = pipeline::LoadCharacterFile(avatars / file, "auto");
    ASSERT_TRUE(automatic.ok()) << file << ": " << automatic.status().message();
    // The automatic map finds the same joints as the hand-written one, the spine's split aside.
    for (int r = 0; r < rig::kNumBoneRoles; ++r) {
      if (r == static_cast<int>(R::kSpine) || r == static_cast<int>(R::kHips)) continue;
      EXPECT_EQ(mapped->character.roles[static_cast<size_t>(r)].joint, automatic->character.roles[static_cast<size_t>(r)].joint)
          << file << " " << rig::BoneRoleName(static_cast<R>(r));
    }
  }
}

TEST(AutoBoneMap, ASkeletonWithoutNamesNamesTheRolesItCannotPlace) {
  rig::Skeleton s;
  for (int j = 0; j < 5; ++j) {
    rig::Joint joint;
    joint.name = "joint" + std::to_string(j);
    joint.parent = j - 1;
    joint.rest_offset = Eigen::Vector3d(0, 0.1, 0);
    s.joints.push_back(joint);
  }
  auto map = AutoBoneMap(s);
  ASSERT_FALSE(map.ok());
  EXPECT_NE(map.status().message().find("left_shoulder"), std::string::npos) << map.status().message();
  EXPECT_NE(map.status().message().find("--map"), std::string::npos);
}

TEST(RetargetFiles, BadInputsGetErrorsNamingThem) {
  const auto dir = test::MakeTempDir("retarget_files");
  // A glTF with a node but no skin and no animation: no skeleton.
  std::ofstream(dir / "empty.gltf") << R"({"asset":{"version":"2.0"},"nodes":[{"name":"box"}],"scenes":[{"nodes":[0]}]})";
  auto none = pipeline::LoadCharacterFile(dir / "empty.gltf", "auto");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("empty.gltf"), std::string::npos) << none.status().message();
  EXPECT_NE(none.status().message().find("skeleton"), std::string::npos) << none.status().message();
  auto unknown = pipeline::LoadCharacterFile(dir / "clip.obj", "auto");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find(".bvh, .glb"), std::string::npos) << unknown.status().message();
  // A target avatar without an animation is no source.
  const rig::RigDefinition rig = Vitruvian();
  const rig::BoneMap vmap = VitruvianMap();
  exporters::GltfExportOptions o;
  o.map = &vmap;
  rig::Clip still = Motion(rig, 1);
  ASSERT_TRUE(exporters::WriteGltf(dir / "still.glb", still, o).ok());
  auto source = pipeline::LoadCharacterFile(dir / "still.glb", "auto");
  ASSERT_TRUE(source.ok()) << source.status().message();
  auto target = pipeline::LoadCharacterFile(test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh", "auto");
  ASSERT_TRUE(target.ok()) << target.status().message();
  const Status s = pipeline::WriteRetargeted(*source, *target, dir / "out.bvh", {});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no animation"), std::string::npos) << s.message();
  // A .glb output needs a glTF target; a bad extension is refused; nothing is written.
  const Status glb = pipeline::WriteRetargeted(*target, *target, dir / "out.glb", {});
  EXPECT_NE(glb.message().find("glTF target"), std::string::npos) << glb.message();
  const Status ext = pipeline::WriteRetargeted(*target, *target, dir / "out.fbx", {});
  EXPECT_NE(ext.message().find(".bvh or .glb"), std::string::npos) << ext.message();
  EXPECT_FALSE(std::filesystem::exists(dir / "out.bvh"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out.glb"));
  std::filesystem::remove_all(dir);
}

TEST(RetargetFiles, TheAvatarKeepsEveryByteAndGainsTheAnimation) {
  const auto dir = test::MakeTempDir("retarget_avatar");
  std::vector<std::filesystem::path> avatars;
  // Our own skinned export as an avatar, always; the Khronos figures when ../shared is there.
  const rig::RigDefinition rig = Vitruvian();
  const rig::BoneMap vmap = VitruvianMap();
  exporters::GltfExportOptions o;
  o.map = &vmap;
  ASSERT_TRUE(exporters::WriteGltf(dir / "ours.glb", Motion(rig, 2), o).ok());
  avatars.push_back(dir / "ours.glb");
  if (!test::SharedDataDir().empty()) {
    avatars.push_back(test::SharedDataDir() / "avatars/khronos/CesiumMan/CesiumMan.glb");
    avatars.push_back(test::SharedDataDir() / "avatars/khronos/RiggedFigure/RiggedFigure.glb");
  } else {
    std::printf("../shared/data is absent: only our own avatar is checked\n");
  }
  auto source = pipeline::LoadCharacterFile(test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh", "auto");
  ASSERT_TRUE(source.ok()) << source.status().message();
  for (const auto& avatar : avatars) {
    auto target = pipeline::LoadCharacterFile(avatar, "auto");
    ASSERT_TRUE(target.ok()) << target.status().message();
    rig::Clip clip;
    ASSERT_TRUE(pipeline::WriteRetargeted(*source, *target, dir / "out.glb", {}, &clip).ok());
    tinygltf::TinyGLTF loader;
    tinygltf::Model before, after;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&before, &err, &warn, avatar.string())) << err;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&after, &err, &warn, (dir / "out.glb").string())) << err;
    // The old data is a prefix of the new buffer; meshes, skins, materials, old accessors and
    // views the same objects.
    ASSERT_GE(after.buffers[0].data.size(), before.buffers[0].data.size());
    EXPECT_TRUE(std::equal(before.buffers[0].data.begin(), before.buffers[0].data.end(), after.buffers[0].data.begin())) << avatar;
    EXPECT_TRUE(before.meshes == after.meshes) << avatar;
    EXPECT_TRUE(before.skins == after.skins) << avatar;
    // Materials field by field: tinygltf's legacy `values` maps hold the defaults it read, which
    // a file written again leaves out, so they differ with nothing changed.
    ASSERT_EQ(before.materials.size(), after.materials.size());
    for (size_t m = 0; m < before.materials.size(); ++m) {
      const tinygltf::Material &x = before.materials[m], &y = after.materials[m];
      EXPECT_TRUE(x.name == y.name && x.pbrMetallicRoughness == y.pbrMetallicRoughness && x.normalTexture == y.normalTexture &&
                  x.occlusionTexture == y.occlusionTexture && x.emissiveTexture == y.emissiveTexture && x.emissiveFactor == y.emissiveFactor &&
                  x.alphaMode == y.alphaMode && x.alphaCutoff == y.alphaCutoff && x.doubleSided == y.doubleSided && x.extensions == y.extensions)
          << avatar << " material " << m;
    }
    EXPECT_TRUE(before.images == after.images && before.textures == after.textures) << avatar;
    ASSERT_GE(after.accessors.size(), before.accessors.size());
    EXPECT_TRUE(std::equal(before.accessors.begin(), before.accessors.end(), after.accessors.begin())) << avatar;
    // The new animation first (what viewers and importers play), named after the source clip;
    // the avatar's own after it, unchanged.
    ASSERT_EQ(after.animations.size(), before.animations.size() + 1);
    EXPECT_EQ(after.animations.front().name, "cmu_131_01_first6");
    EXPECT_TRUE(std::equal(before.animations.begin(), before.animations.end(), after.animations.begin() + 1)) << avatar;
    // Read back, the first animation is the retargeted clip.
    auto back = exporters::ReadGltfClip(dir / "out.glb", {.animation = 0, .frame_rate_hz = clip.frame_rate_hz()});
    ASSERT_TRUE(back.ok()) << back.status().message();
    ASSERT_EQ(back->clip.num_frames(), clip.num_frames());
    for (int f = 0; f < clip.num_frames(); ++f) {
      const auto a = World(clip.skeleton, clip.poses[static_cast<size_t>(f)]);
      const auto b = World(back->clip.skeleton, back->clip.poses[static_cast<size_t>(f)]);
      for (size_t j = 0; j < a.size(); ++j) ASSERT_LT((a[j].translation() - b[j].translation()).norm(), 1e-5) << avatar << " " << f << " " << j;
    }
    // --replace-clips: the new clip alone, named as asked.
    pipeline::RetargetFilesOptions replace;
    replace.existing_clips = exporters::ExistingClips::kReplace;
    replace.animation_name = "walk";
    ASSERT_TRUE(pipeline::WriteRetargeted(*source, *target, dir / "only.glb", replace).ok());
    tinygltf::Model only;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&only, &err, &warn, (dir / "only.glb").string())) << err;
    ASSERT_EQ(only.animations.size(), 1u) << avatar;
    EXPECT_EQ(only.animations[0].name, "walk");
    EXPECT_TRUE(before.meshes == only.meshes && before.skins == only.skins) << avatar;
  }
  std::filesystem::remove_all(dir);
}

// The issue's targets on the shared avatars: a CMU walk onto CesiumMan, RiggedFigure,
// RobotExpressive (its feet IK bones outside the leg chain) and a VRM: the feet as high above the
// floor in the source's contacts as the source's own (scaled), bone directions within 10 degrees
// median, and the new clip the file's first animation.
TEST(RetargetFiles, FeetOnTheFloorAndBoneDirectionsOnEveryAvatar) {
  if (test::SharedDataDir().empty()) GTEST_SKIP() << "../shared/data is absent: the avatars and the CMU walk are there";
  const auto shared = test::SharedDataDir();
  auto source = pipeline::LoadCharacterFile(shared / "mocap/cmu/cmu_02_01.bvh", "auto");
  ASSERT_TRUE(source.ok()) << source.status().message();
  auto own = pipeline::EvaluateRetarget(source->clip, source->character, source->clip, source->character);
  ASSERT_TRUE(own.ok());
  const auto dir = test::MakeTempDir("retarget_feet");
  for (const char* avatar : {"avatars/khronos/CesiumMan/CesiumMan.glb", "avatars/khronos/RiggedFigure/RiggedFigure.glb",
                             "avatars/robot-expressive/RobotExpressive.glb", "avatars/vrm/VRMC_vrm_expressions_isBinary_Overrides.vrm"}) {
    auto target = pipeline::LoadCharacterFile(shared / avatar, "auto");
    ASSERT_TRUE(target.ok()) << target.status().message();
    rig::Clip clip;
    ASSERT_TRUE(pipeline::WriteRetargeted(*source, *target, dir / "out.glb", {}, &clip).ok()) << avatar;
    auto e = pipeline::EvaluateRetarget(source->clip, source->character, clip, target->character);
    ASSERT_TRUE(e.ok());
    std::printf("%s: feet above the floor in contacts median %.1f cm (the source's own %.1f), max %.1f; bone directions median %.1f, "
                "p90 %.1f deg (worst bone %s, median %.1f); end effectors median %.1f %%\n",
                avatar, e->foot_height_median_cm, own->foot_height_median_cm, e->foot_height_max_cm, e->direction_median_deg,
                e->direction_p90_deg, e->worst_bone.c_str(), e->worst_bone_median_deg, e->effector_median_pct);
    EXPECT_NEAR(e->foot_height_median_cm, own->foot_height_median_cm, 1.5) << avatar;
    EXPECT_LT(e->direction_median_deg, 10) << avatar;
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, (dir / "out.glb").string())) << err;
    ASSERT_FALSE(model.animations.empty());
    EXPECT_EQ(model.animations[0].name, "cmu_02_01") << avatar;
  }
  // RobotExpressive's boots hang from Foot.L/R, IK targets under the root: they ride on the
  // shins, so they walk with the legs instead of staying where the root puts them.
  auto robot = pipeline::LoadCharacterFile(shared / "avatars/robot-expressive/RobotExpressive.glb", "auto");
  ASSERT_TRUE(robot.ok());
  ASSERT_EQ(robot->character.followers.size(), 2u);
  rig::Clip clip;
  ASSERT_TRUE(pipeline::WriteRetargeted(*source, *robot, dir / "robot.glb", {}, &clip).ok());
  const rig::Skeleton& k = robot->character.skeleton;
  const int foot = k.FindJoint("Foot.L"), shin = k.FindJoint("LowerLeg.L");
  ASSERT_GE(foot, 0);
  for (int f = 0; f < clip.num_frames(); f += 7) {
    const auto w = World(k, clip.poses[static_cast<size_t>(f)]);
    const Eigen::Vector3d end = w[static_cast<size_t>(shin)] * *k.joints[static_cast<size_t>(shin)].end_site;
    ASSERT_LT((w[static_cast<size_t>(foot)].translation() - end).norm(), 1e-6) << "frame " << f;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::retarget
