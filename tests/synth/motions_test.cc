// Procedural motions: continuous, deterministic, framed inside the image; BVH clips normalised
// to the subject's height, upright and facing the front camera.
#include "geomocap/synth/motions.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomocap/rig/bvh_reader.h"
#include "synth_test_util.h"

namespace geomocap::synth {
namespace {

using rig::BoneRole;

PreparedMotion Procedural(const std::string& name, double rate, uint64_t seed = 0, int frames = 0) {
  MotionOptions o;
  o.frame_rate_hz = rate;
  o.seed = seed;
  o.num_frames = frames;
  auto clip = MakeProceduralMotion(name, test::Vitruvian(), o);
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  PrepareOptions p;
  p.facing = Facing::kFileAxes;
  auto m = PrepareMotion(*clip, test::VitruvianMap(), p);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return *m;
}

std::vector<SubjectFrame> Frames(const PreparedMotion& m) {
  std::vector<SubjectFrame> out(static_cast<size_t>(m.clip.num_frames()));
  SubjectContext ctx;
  for (int k = 0; k < m.clip.num_frames(); ++k) SubjectAt(m, k * m.clip.frame_time_s, &ctx, &out[static_cast<size_t>(k)]);
  return out;
}

double MaxStep(const std::vector<SubjectFrame>& f) {
  double worst = 0;
  for (size_t k = 1; k < f.size(); ++k)
    for (size_t j = 0; j < f[k].joints.size(); ++j) worst = std::max(worst, (f[k].joints[j] - f[k - 1].joints[j]).norm());
  return worst;
}

TEST(Motions, EveryNameIsKnownAndHasItsLength) {
  ASSERT_EQ(ProceduralMotionNames().size(), 6u);
  for (const std::string& name : ProceduralMotionNames()) {
    const PreparedMotion m = Procedural(name, 30);
    EXPECT_EQ(m.clip.num_frames(), DefaultFrames(name, 30)) << name;
    EXPECT_TRUE(m.clip.Validate().ok()) << name;
  }
  EXPECT_FALSE(MakeProceduralMotion("moonwalk", test::Vitruvian(), {}).ok());
  double s, e;
  DefaultDistanceSchedule("ballet", &s, &e);
  EXPECT_LT(e, s);
}

TEST(Motions, AreContinuousNoJointJumps) {
  for (const std::string& name : ProceduralMotionNames()) {
    const double step30 = MaxStep(Frames(Procedural(name, 30)));
    const double step60 = MaxStep(Frames(Procedural(name, 60)));
    // Plausible speeds: no joint moves more than 30 cm in a 30 Hz frame (9 m/s).
    EXPECT_LT(step30, 0.30) << name;
    // Continuity: halving the time step halves the largest step (a jump would not shrink).
    EXPECT_LT(step60, 0.6 * step30 + 1e-3) << name;
  }
}

TEST(Motions, StayOnTheFloorAndUpright) {
  for (const std::string& name : ProceduralMotionNames()) {
    for (const SubjectFrame& f : Frames(Procedural(name, 30))) {
      const double feet = std::min({f.roles[static_cast<size_t>(BoneRole::kLeftToe)].y(),
                                    f.roles[static_cast<size_t>(BoneRole::kRightToe)].y(),
                                    f.roles[static_cast<size_t>(BoneRole::kLeftAnkle)].y() - 0.07,
                                    f.roles[static_cast<size_t>(BoneRole::kRightAnkle)].y() - 0.07});
      EXPECT_GT(feet, -0.03) << name;  // never below the floor
      EXPECT_LT(feet, 0.2) << name;    // jumps are hops
      EXPECT_GT(f.roles[static_cast<size_t>(BoneRole::kHeadTop)].y(), 1.0) << name;
    }
  }
}

TEST(Motions, AreDeterministicAndTheSeedVariesThem) {
  const auto a = Frames(Procedural("dodge", 30, 3)), b = Frames(Procedural("dodge", 30, 3));
  const auto c = Frames(Procedural("dodge", 30, 4));
  double same = 0, differ = 0;
  for (size_t k = 0; k < a.size(); ++k)
    for (size_t j = 0; j < a[k].joints.size(); ++j) {
      same = std::max(same, (a[k].joints[j] - b[k].joints[j]).norm());
      differ = std::max(differ, (a[k].joints[j] - c[k].joints[j]).norm());
    }
  EXPECT_EQ(same, 0.0);
  EXPECT_GT(differ, 0.01);
}

TEST(Motions, StayInsideTheImageWithAutoFraming) {
  for (const std::string& name : ProceduralMotionNames()) {
    const PreparedMotion m = Procedural(name, 15);
    std::vector<std::vector<Primitive>> bodies;
    for (const SubjectFrame& f : Frames(m)) {
      bodies.emplace_back();
      BuildBody(f.roles, {}, &bodies.back());
    }
    for (const ViewOptions& view : {test::kFront, test::kSide}) {
      CameraOptions cam;
      cam.image_size = {160, 120};
      DefaultDistanceSchedule(name, &cam.distance_factor_start, &cam.distance_factor_end);
      const ViewRig rig = FrameView(cam, view, 1.75, bodies);
      const int n = static_cast<int>(bodies.size());
      std::vector<Primitive2D> p;
      cv::Mat mask;
      int tallest = 0;
      for (int k = 0; k < n; ++k) {
        ProjectBody(bodies[static_cast<size_t>(k)], CameraAt(rig, k, n), &p);
        RasteriseMask(p, cam.image_size, 0, &mask);
        ASSERT_GT(cv::countNonZero(mask), 50) << name << " " << view.name << " " << k;
        const int border = cv::countNonZero(mask.row(0)) + cv::countNonZero(mask.row(mask.rows - 1)) +
                           cv::countNonZero(mask.col(0)) + cv::countNonZero(mask.col(mask.cols - 1));
        EXPECT_EQ(border, 0) << name << " " << view.name << " frame " << k;
        tallest = std::max(tallest, cv::boundingRect(mask).height);
      }
      EXPECT_GT(tallest, 40) << name << " " << view.name;  // framed, not lost in the distance
    }
  }
}

TEST(Motions, VitruvianMeasuresItsOwnHeight) {
  const rig::RigDefinition r = test::Vitruvian();
  auto map = rig::ResolveBoneMap(test::VitruvianMap(), r.skeleton);
  ASSERT_TRUE(map.ok());
  EXPECT_NEAR(MeasureHeight(r.skeleton, rig::RestPose(r.skeleton), *map), 1.0, 0.02);
  // T-pose subject of 1.75 m: head top at 1.75 m, feet on the floor, left hand on +X.
  const PreparedMotion m = test::Posed({});
  SubjectContext ctx;
  SubjectFrame f;
  SubjectAt(m, 0, &ctx, &f);
  EXPECT_NEAR(f.roles[static_cast<size_t>(BoneRole::kHeadTop)].y(), 1.75, 0.04);
  EXPECT_GT(f.roles[static_cast<size_t>(BoneRole::kLeftHandTip)].x(), 0.7);
  // Child: shorter limbs, same trunk.
  const PreparedMotion child = test::Posed({}, 1.75, LimbLengthFactor(BodyShape::kChild));
  SubjectFrame c;
  SubjectAt(child, 0, &ctx, &c);
  EXPECT_LT(c.roles[static_cast<size_t>(BoneRole::kLeftHandTip)].x(), 0.9 * f.roles[static_cast<size_t>(BoneRole::kLeftHandTip)].x());
  EXPECT_NEAR(c.roles[static_cast<size_t>(BoneRole::kLeftToe)].y(), f.roles[static_cast<size_t>(BoneRole::kLeftToe)].y(), 0.01);
}

TEST(Motions, RealClipsAreNormalisedUprightAndFaceTheCamera) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto mocap = geomocap::test::SharedDataDir() / "mocap";
  const std::pair<const char*, const char*> cases[] = {
      {"cmu/cmu_01_01.bvh", "cmu"}, {"cmu/cmu_131_01.bvh", "cmu_131"},
      {"bandai-namco/dataset-1_walk_normal_001.bvh", "bandai_namco"},
      {"edge-cases/mixamo_test_freebvh.bvh", "mixamo"}, {"edge-cases/test_mocapbank.bvh", "biovision19"}};
  for (const auto& [file, map_name] : cases) {
    auto bvh = rig::ReadBvh(mocap / file);
    ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
    auto map = rig::LoadBoneMapJson(geomocap::test::SourceDir() / "rigs" / "maps" / (std::string(map_name) + ".json"));
    ASSERT_TRUE(map.ok()) << map.status().ToString();
    auto m = PrepareMotion(bvh->clip, *map, {});
    ASSERT_TRUE(m.ok()) << file << ": " << m.status().ToString();
    SubjectContext ctx;
    SubjectFrame f;
    SubjectAt(*m, 0, &ctx, &f);
    const double top = f.roles[static_cast<size_t>(BoneRole::kHeadTop)].y();
    EXPECT_GT(top, 1.55) << file;  // a standing 1.75 m subject, within the height estimate
    EXPECT_LT(top, 1.95) << file;
    // A head: the head top is well above the neck even where the file's End Site has no length.
    EXPECT_GT(top - f.roles[static_cast<size_t>(BoneRole::kNeck)].y(), 0.15) << file;
    for (BoneRole tip : {BoneRole::kLeftHandTip, BoneRole::kRightHandTip, BoneRole::kLeftToe})
      EXPECT_GT((f.roles[static_cast<size_t>(tip)] - f.roles[static_cast<size_t>(tip) - 1]).norm(), 0.05) << file;
    EXPECT_GT(f.roles[static_cast<size_t>(BoneRole::kLeftHip)].x(), f.roles[static_cast<size_t>(BoneRole::kRightHip)].x()) << file;
    EXPECT_NEAR(f.roles[static_cast<size_t>(BoneRole::kLeftHip)].z(), f.roles[static_cast<size_t>(BoneRole::kRightHip)].z(), 0.02) << file;
  }
}

}  // namespace
}  // namespace geomocap::synth
