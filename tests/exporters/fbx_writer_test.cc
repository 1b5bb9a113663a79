// Binary FBX: read back by assimp's FBX importer (the joints by name, the skinned body, every
// frame's joint positions against the clip's forward kinematics, the take's length and rate),
// and by our record reader for what assimp hides: GlobalSettings (rate, span, unit, axes), key
// times exactly k / rate in FBX time, Euler curves without a jump between keys through several
// whole turns, the footer. Bad clips and paths leave nothing.
#include "geomocap/exporters/fbx_writer.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "assimp_positions.h"
#include "fbx_records.h"
#include "geomocap/rig/bvh_reader.h"
#include "support/test_paths.h"
#include "test_clips.h"

namespace geomocap::exporters {
namespace {

constexpr std::int64_t kTicks = 46186158000;

// Every exported joint's world position within `tolerance` (file units) of the clip's, every
// frame, through assimp; returns the worst error.
double ExpectSameMotion(const std::filesystem::path& file, const rig::Clip& clip, const FbxExportOptions& o, double tolerance) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(file.string(), 0);
  EXPECT_NE(scene, nullptr) << file << ": " << importer.GetErrorString();
  if (scene == nullptr) return -1;
  EXPECT_EQ(scene->mNumAnimations, 1u) << file;
  const ExportSkeleton skeleton = MakeExportSkeleton(clip.skeleton, o.names, o.map, o.bone_axes);
  double worst = 0;
  std::string where;
  for (int f = 0; f < clip.num_frames(); ++f) {
    const auto got = test_assimp::ImportedPositions(scene, f * clip.frame_time_s);
    for (const auto& [name, p] : test_clips::ExportedPositions(skeleton, clip, clip.poses[static_cast<size_t>(f)])) {
      const auto it = got.find(name);
      EXPECT_NE(it, got.end()) << file << ": no node " << name;
      if (it == got.end()) return -1;
      const double e = (it->second - o.units_per_metre * p).norm();
      if (e > worst) worst = e, where = name + " at frame " + std::to_string(f);
    }
  }
  std::printf("%s: %d frames, %d joints, max joint error %.2g (file units, %s)\n", file.filename().c_str(), clip.num_frames(), skeleton.size(),
              worst, where.c_str());
  EXPECT_LT(worst, tolerance) << file << " " << where;
  return worst;
}

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The Objects records of `type` in a parsed file.
std::vector<const test_fbx::Node*> Objects(const test_fbx::File& file, const std::string& type) {
  const test_fbx::Node* objects = file.root.Child("Objects");
  return objects == nullptr ? std::vector<const test_fbx::Node*>{} : objects->Children(type);
}

class FbxWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = test_clips::Vitruvian();
    map_ = test_clips::VitruvianMap();
    clip_ = test_clips::Motion(rig_, 90, 11);
    options_.map = &map_;
    dir_ = test::MakeTempDir("fbx_writer");
  }
  rig::RigDefinition rig_;
  rig::BoneMap map_;
  rig::Clip clip_;
  FbxExportOptions options_;
  std::filesystem::path dir_;
};

TEST_F(FbxWriterTest, AssimpReadsTheSkeletonTheBodyAndEveryFrame) {
  for (const double unit : {100.0, 1.0}) {
    FbxExportOptions o = options_;
    o.units_per_metre = unit;
    const std::filesystem::path file = dir_ / (unit == 100 ? "clip_cm.fbx" : "clip_m.fbx");
    ASSERT_TRUE(WriteFbx(file, clip_, o).ok());
    // Float keys of 1-2 m (100-200 cm) through a chain of ~8 joints: a few micrometres.
    ExpectSameMotion(file, clip_, o, 2e-5 * unit);
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(file.string(), 0);
    ASSERT_NE(scene, nullptr);
    ASSERT_GE(scene->mNumMeshes, 1u);
    EXPECT_GT(scene->mMeshes[0]->mNumVertices, 500u);
    EXPECT_GE(scene->mMeshes[0]->mNumBones, 15u);
    // The take: the clip's rate and length.
    const aiAnimation* a = scene->mAnimations[0];
    EXPECT_NEAR(a->mDuration / a->mTicksPerSecond, clip_.duration_s(), 1e-6) << a->mDuration << " ticks at " << a->mTicksPerSecond;
    for (unsigned c = 0; c < a->mNumChannels; ++c) EXPECT_EQ(a->mChannels[c]->mNumRotationKeys, 90u) << a->mChannels[c]->mNodeName.C_Str();
    // The unit, as assimp reads GlobalSettings.
    float factor = 0;
    int rate = 0;
    ASSERT_TRUE(scene->mMetaData != nullptr && scene->mMetaData->Get("UnitScaleFactor", factor) && scene->mMetaData->Get("FrameRate", rate));
    EXPECT_FLOAT_EQ(factor, static_cast<float>(100 / unit));
    EXPECT_EQ(rate, 6);  // TimeMode: 30 fps
    EXPECT_STREQ(a->mName.C_Str(), "capture");
  }
}

TEST_F(FbxWriterTest, SettingsKeyTimesAndUnwrappedCurvesAsStored) {
  // The root turns three whole times about its vertical, and tilts: its yaw curve must climb
  // through 1080 degrees, never jump back by 360 between keys.
  rig::Clip spin = clip_;
  for (int f = 0; f < spin.num_frames(); ++f) {
    const double yaw = 3 * 2 * std::numbers::pi * f / (spin.num_frames() - 1);
    spin.poses[static_cast<size_t>(f)].local_rotations[0] =
        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.3 * std::sin(0.2 * f), Eigen::Vector3d::UnitX());
  }
  ASSERT_TRUE(WriteFbx(dir_ / "spin.fbx", spin, options_).ok());
  const std::string bytes = ReadAll(dir_ / "spin.fbx");
  auto parsed = test_fbx::ParseFbx(bytes);
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_EQ(parsed->version, 7400u);
  // The footer: a 16-byte code, 4 zeros, 1-16 bytes of padding to a multiple of 16, the version,
  // 120 zeros, a 16-byte code.
  ASSERT_GE(parsed->footer_bytes, 161u);
  ASSERT_LE(parsed->footer_bytes, 176u);
  const size_t start = bytes.size() - parsed->footer_bytes, pad = parsed->footer_bytes - 160;
  EXPECT_EQ((start + 20 + pad) % 16, 0u);
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + start + 20 + pad, 4);
  EXPECT_EQ(version, 7400u);
  EXPECT_EQ(bytes.substr(start + 24 + pad, 120), std::string(120, '\0'));

  const test_fbx::Node* settings = parsed->root.Child("GlobalSettings");
  ASSERT_NE(settings, nullptr);
  auto number = [&](const char* name) {
    const test_fbx::Node* p = settings->Property70(name);
    EXPECT_NE(p, nullptr) << name;
    return p == nullptr ? std::nan("") : p->Number(4);
  };
  const double stop = static_cast<double>(89 * (kTicks / 30));
  EXPECT_EQ(number("TimeMode"), 6);  // 30 fps
  EXPECT_EQ(number("CustomFrameRate"), 30);
  EXPECT_EQ(number("TimeSpanStart"), 0);
  EXPECT_EQ(number("TimeSpanStop"), stop);
  EXPECT_EQ(number("UnitScaleFactor"), 1);  // centimetres
  EXPECT_EQ(number("UpAxis"), 1);
  EXPECT_EQ(number("FrontAxis"), 2);
  EXPECT_EQ(number("FrontAxisSign"), 1);
  const auto stacks = Objects(*parsed, "AnimationStack");
  ASSERT_EQ(stacks.size(), 1u);
  EXPECT_EQ(stacks[0]->Text(1), std::string("capture\0\1AnimStack", 18));
  EXPECT_EQ(stacks[0]->Property70("LocalStop")->Number(4), stop);

  // Key k at exactly k * (ticks / 30); no curve steps by 180 degrees or more between keys (which
  // three.js's FBXLoader takes for a wrap).
  const auto curves = Objects(*parsed, "AnimationCurve");
  ASSERT_GE(curves.size(), 3u * 22);
  double climb = 0, worst_step = 0;
  for (const test_fbx::Node* c : curves) {
    const auto& times = std::get<std::vector<std::int64_t>>(c->Child("KeyTime")->properties[0]);
    const auto& values = std::get<std::vector<double>>(c->Child("KeyValueFloat")->properties[0]);
    ASSERT_EQ(times.size(), 90u);
    ASSERT_EQ(values.size(), 90u);
    for (size_t k = 0; k < times.size(); ++k) ASSERT_EQ(times[k], static_cast<std::int64_t>(k) * (kTicks / 30));
    for (size_t k = 1; k < values.size(); ++k) {
      worst_step = std::max(worst_step, std::abs(values[k] - values[k - 1]));
      ASSERT_LT(std::abs(values[k] - values[k - 1]), 180.0) << "key " << k;
    }
    climb = std::max(climb, std::abs(values.back() - values.front()));
  }
  EXPECT_NEAR(climb, 1080, 5);  // the yaw curve, unwrapped
  std::printf("spin.fbx: %zu curves, largest step between keys %.1f degrees\n", curves.size(), worst_step);
  ExpectSameMotion(dir_ / "spin.fbx", spin, options_, 2e-3);
}

TEST_F(FbxWriterTest, FrameRatesAsFbxNamesThem) {
  EXPECT_EQ(FbxTimeMode(30), 6);
  EXPECT_EQ(FbxTimeMode(24), 11);
  EXPECT_EQ(FbxTimeMode(25), 10);
  EXPECT_EQ(FbxTimeMode(60), 3);
  EXPECT_EQ(FbxTimeMode(120), 1);
  EXPECT_EQ(FbxTimeMode(30 / 1.001), 9);
  EXPECT_EQ(FbxTimeMode(12.5), 14);
  for (const double fps : {24.0, 12.5}) {
    rig::Clip c = clip_;
    c.frame_time_s = 1 / fps;
    const std::filesystem::path file = dir_ / ("rate" + std::to_string(static_cast<int>(fps)) + ".fbx");
    ASSERT_TRUE(WriteFbx(file, c, options_).ok());
    auto parsed = test_fbx::ParseFbx(ReadAll(file));
    ASSERT_TRUE(parsed.ok());
    const test_fbx::Node* settings = parsed->root.Child("GlobalSettings");
    EXPECT_EQ(settings->Property70("TimeMode")->Number(4), FbxTimeMode(fps));
    EXPECT_DOUBLE_EQ(settings->Property70("CustomFrameRate")->Number(4), fps);
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(file.string(), 0);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    EXPECT_NEAR(scene->mAnimations[0]->mDuration / scene->mAnimations[0]->mTicksPerSecond, c.duration_s(), 1e-6) << fps;
    ExpectSameMotion(file, c, options_, 2e-3);
  }
}

TEST_F(FbxWriterTest, RealClipWithEndSitesReadsBack) {
  auto in = rig::ReadBvh(test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh");
  ASSERT_TRUE(in.ok()) << in.status().message();
  test_clips::Scale(&in->clip, 0.056444);  // CMU units to metres
  FbxExportOptions o;
  o.names = BoneNames::kRig;
  ASSERT_TRUE(WriteFbx(dir_ / "cmu.fbx", in->clip, o).ok());
  ExpectSameMotion(dir_ / "cmu.fbx", in->clip, o, 2e-3);
  // Each End Site is a leaf joint "<joint>_End".
  const ExportSkeleton s = MakeExportSkeleton(in->clip.skeleton, o.names, nullptr);
  int ends = 0;
  for (const rig::Joint& j : in->clip.skeleton.joints) ends += j.end_site ? 1 : 0;
  EXPECT_EQ(s.size(), in->clip.skeleton.num_joints() + ends);
  EXPECT_EQ(s.joints.back().name.substr(s.joints.back().name.size() - 4), "_End");
}

TEST_F(FbxWriterTest, BadClipsAndPathsLeaveNothing) {
  rig::Clip nan = clip_;
  nan.poses[2].local_rotations[3].w() = std::nan("");
  Status s = WriteFbx(dir_ / "nan.fbx", nan, options_);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("frame 2"), std::string::npos) << s.message();
  rig::Clip empty = clip_;
  empty.poses.clear();
  EXPECT_NE(WriteFbx(dir_ / "empty.fbx", empty, options_).message().find("no frames"), std::string::npos);
  FbxExportOptions bad = options_;
  bad.units_per_metre = 0;
  EXPECT_NE(WriteFbx(dir_ / "unit.fbx", clip_, bad).message().find("unit"), std::string::npos);
  s = WriteFbx(dir_ / "missing-dir" / "clip.fbx", clip_, options_);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("missing-dir"), std::string::npos) << s.message();
  EXPECT_EQ(test::CountFiles(dir_), 0u);
}

}  // namespace
}  // namespace geomocap::exporters
