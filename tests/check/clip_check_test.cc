// geomocap check: clips written by our own exporters pass; copies corrupted in known ways (a
// NaN in a BVH motion line, a truncated GLB, a non-unit quaternion, a 180-degree flip, a
// sliding foot, a file that is no clip) fail or warn with the frame, joint and figure that
// say why; real CMU and Khronos files when ../shared is present.
#include "geomocap/check/clip_check.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.h"
#include "exporters/test_clips.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"

namespace geomocap::check {
namespace {

using R = rig::BoneRole;
constexpr double kPi = std::numbers::pi;

struct Rig {
  rig::RigDefinition def = exporters::test_clips::Vitruvian();
  rig::BoneMap map = exporters::test_clips::VitruvianMap();
  int Joint(R role) const {
    const auto resolved = rig::ResolveBoneMap(map, def.skeleton);
    EXPECT_TRUE(resolved.ok());
    return (*resolved)[static_cast<size_t>(role)].joint;
  }
};

// Standing still, feet on the plane through the origin, arms and spine swinging smoothly:
// nothing for check to complain about. `root_x(f)` moves the whole body along X (a sliding
// foot when the feet stay down).
rig::Clip Standing(const Rig& r, int frames, double (*root_x)(int) = nullptr) {
  const rig::Skeleton& s = r.def.skeleton;
  rig::Pose rest = rig::RestPose(s);
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  rig::ComputeWorldTransforms(s, rest, world);
  auto character = retarget::MakeCharacter(s, rest, r.map);
  EXPECT_TRUE(character.ok());
  double lowest = 1e9;
  for (R role : {R::kLeftAnkle, R::kRightAnkle, R::kLeftToe, R::kRightToe}) lowest = std::min(lowest, retarget::RolePosition(*character, world, role).y());
  rig::Clip clip;
  clip.skeleton = s;
  clip.frame_time_s = 1.0 / 30;
  for (int f = 0; f < frames; ++f) {
    rig::Pose p = rest;
    p.root_translation.y() -= lowest;
    if (root_x != nullptr) p.root_translation.x() += root_x(f);
    for (R role : {R::kLeftShoulder, R::kRightShoulder, R::kLeftElbow, R::kSpine}) {
      p.local_rotations[static_cast<size_t>(r.Joint(role))] = Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * std::sin(0.2 * f), Eigen::Vector3d::UnitX()));
    }
    clip.poses.push_back(p);
  }
  return clip;
}

std::filesystem::path Dir() {
  static const std::filesystem::path dir = test::MakeTempDir("clip_check");
  return dir;
}

std::filesystem::path Write(const std::string& name, const std::string& bytes) {
  const std::filesystem::path p = Dir() / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string Bvh(const Rig& r, const rig::Clip& clip) {
  exporters::BvhExportOptions o;
  o.map = &r.map;
  auto text = exporters::FormatBvh(clip, o);
  EXPECT_TRUE(text.ok()) << text.status().message();
  return *text;
}

std::string Glb(const Rig& r, const rig::Clip& clip) {
  exporters::GltfExportOptions o;
  o.map = &r.map;
  auto file = exporters::FormatGltf(clip, o, exporters::GltfContainer::kGlb);
  EXPECT_TRUE(file.ok()) << file.status().message();
  return file->main;
}

// The check without the validator (its own tests are below, through the CLI).
ClipCheckReport Check(const std::filesystem::path& path) {
  auto report = CheckClipFile(path);
  EXPECT_TRUE(report.ok()) << report.status().message();
  return report.ok() ? *report : ClipCheckReport{};
}

int Count(const ClipCheckReport& r, const std::string& code) {
  return static_cast<int>(std::count_if(r.issues.begin(), r.issues.end(), [&](const CheckIssue& i) { return i.code == code; }));
}

const CheckIssue* First(const ClipCheckReport& r, const std::string& code) {
  for (const CheckIssue& i : r.issues) {
    if (i.code == code) return &i;
  }
  return nullptr;
}

TEST(ClipCheck, CleanBvhPassesStrictWithItsStructureAndFeet) {
  const Rig r;
  const rig::Clip clip = Standing(r, 60);
  const ClipCheckReport rep = Check(Write("clean.bvh", Bvh(r, clip)));
  EXPECT_EQ(rep.format, "bvh");
  EXPECT_EQ(rep.frames, 60);
  EXPECT_NEAR(rep.frame_time_s, 1.0 / 30, 1e-6);
  // Every joint a JOINT, each leaf closed by a zero End Site (export_skeleton.h).
  EXPECT_EQ(rep.joint_names.size(), clip.skeleton.joints.size());
  EXPECT_EQ(rep.end_sites, 5);
  EXPECT_EQ(rep.channels, 6 + 3 * (static_cast<int>(rep.joint_names.size()) - 1));
  EXPECT_EQ(rep.non_finite, 0);
  EXPECT_EQ(rep.flips, 0);
  ASSERT_TRUE(rep.feet.checked) << rep.feet.why_not;
  EXPECT_EQ(rep.feet.unit, "metres");
  EXPECT_EQ(rep.feet.up, Eigen::Vector3d::UnitY());
  EXPECT_NEAR(rep.feet.lowest_m, 0, 1e-4);
  EXPECT_NEAR(rep.feet.ground_m, 0, 1e-4);
  EXPECT_DOUBLE_EQ(rep.feet.contact_share, 1);
  EXPECT_EQ(rep.feet.contacts, 2);
  EXPECT_DOUBLE_EQ(rep.feet.skating_share, 0);
  EXPECT_NEAR(rep.feet.mean_slide_m, 0, 1e-5);
  EXPECT_TRUE(rep.Passed(/*strict=*/true)) << FormatClipCheckText(rep);
}

TEST(ClipCheck, CleanGlbPassesStrictWithUnitQuaternions) {
  const Rig r;
  const ClipCheckReport rep = Check(Write("clean.glb", Glb(r, Standing(r, 60))));
  EXPECT_EQ(rep.format, "glb");
  EXPECT_EQ(rep.frames, 60);
  EXPECT_EQ(rep.skins, 1);
  EXPECT_EQ(rep.animations, 1);
  EXPECT_GT(rep.rotation_keys, 60 * 10);
  EXPECT_NEAR(rep.min_quaternion_norm, 1, 1e-6);
  EXPECT_NEAR(rep.max_quaternion_norm, 1, 1e-6);
  EXPECT_EQ(rep.off_unit_quaternions, 0);
  ASSERT_TRUE(rep.feet.checked) << rep.feet.why_not;
  EXPECT_DOUBLE_EQ(rep.feet.contact_share, 1);
  EXPECT_TRUE(rep.Passed(true)) << FormatClipCheckText(rep);
}

// Line number of frame `frame`'s motion line (0-based frames).
size_t FrameLine(const std::vector<std::string>& lines, int frame) {
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].starts_with("Frame Time:")) return i + 1 + static_cast<size_t>(frame);
  }
  ADD_FAILURE() << "no Frame Time line";
  return 0;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

TEST(ClipCheck, NanInBvhMotionLineNamesFrameLineJointAndChannel) {
  const Rig r;
  const std::string clean = Bvh(r, Standing(r, 60));
  auto parsed = rig::ParseBvh(clean, "clean");
  ASSERT_TRUE(parsed.ok());
  std::vector<std::string> lines = Lines(clean);
  const size_t at = FrameLine(lines, 7);
  std::istringstream tokens(lines[at]);
  std::vector<std::string> values;
  for (std::string t; tokens >> t;) values.push_back(t);
  values[3] = "nan";  // the root's first rotation channel
  values[9] = "-inf";
  std::string line;
  for (const std::string& v : values) line += v + " ";
  lines[at] = line;
  const ClipCheckReport rep = Check(Write("nan.bvh", Join(lines)));
  EXPECT_EQ(rep.non_finite, 2);
  EXPECT_EQ(rep.frames, 60);  // the rest of the file is still read
  ASSERT_EQ(Count(rep, "non_finite"), 2);
  const CheckIssue* first = First(rep, "non_finite");
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->severity, IssueSeverity::kError);
  EXPECT_EQ(first->frame, 7);
  const std::string root = parsed->clip.skeleton.joints[0].name;
  EXPECT_EQ(first->message, "nan.bvh:" + std::to_string(at + 1) + ": frame 7: joint '" + root + "' " +
                                rig::BvhChannelName(parsed->channels[0][3]) + " is 'nan'");
  // Held at the previous frame's value, a NaN makes no flip.
  EXPECT_EQ(rep.flips, 0);
  EXPECT_FALSE(rep.Passed(false));
}

TEST(ClipCheck, TruncatedGlbIsAnErrorNamingTheFileAndTheCut) {
  const Rig r;
  const std::string glb = Glb(r, Standing(r, 30));
  const auto path = Write("truncated.glb", glb.substr(0, glb.size() / 2));
  auto rep = CheckClipFile(path);
  ASSERT_FALSE(rep.ok());
  EXPECT_EQ(rep.status().code(), StatusCode::kDataError);
  EXPECT_NE(rep.status().message().find(path.string()), std::string::npos) << rep.status().message();
  EXPECT_NE(rep.status().message().find("truncated GLB: the header declares " + std::to_string(glb.size()) + " bytes, the file has " +
                                        std::to_string(glb.size() / 2)),
            std::string::npos)
      << rep.status().message();
}

// Multiplies rotation key `key` of the first rotation channel of a GLB by `factor`, in place.
std::string ScaleRotationKey(std::string glb, int key, float factor, std::string* node) {
  uint32_t json_len = 0;
  std::memcpy(&json_len, glb.data() + 12, 4);
  const nlohmann::json j = nlohmann::json::parse(glb.substr(20, json_len));
  const size_t bin = 20 + json_len + 8;
  for (const auto& ch : j["animations"][0]["channels"]) {
    if (ch["target"]["path"] != "rotation") continue;
    *node = j["nodes"][ch["target"]["node"].get<size_t>()].value("name", "");
    const auto& acc = j["accessors"][j["animations"][0]["samplers"][ch["sampler"].get<size_t>()]["output"].get<size_t>()];
    const auto& view = j["bufferViews"][acc["bufferView"].get<size_t>()];
    const size_t at = bin + view.value("byteOffset", size_t{0}) + acc.value("byteOffset", size_t{0}) + 16 * static_cast<size_t>(key);
    for (size_t c = 0; c < 4; ++c) {
      float v = 0;
      std::memcpy(&v, glb.data() + at + 4 * c, 4);
      v *= factor;
      std::memcpy(glb.data() + at + 4 * c, &v, 4);
    }
    return glb;
  }
  ADD_FAILURE() << "no rotation channel";
  return glb;
}

TEST(ClipCheck, NonUnitQuaternionsInGltfAreWarningsWithinToleranceErrorsBeyond) {
  const Rig r;
  std::string node;
  std::string glb = ScaleRotationKey(Glb(r, Standing(r, 30)), 3, 1.01f, &node);
  glb = ScaleRotationKey(glb, 5, 1.5f, &node);
  const ClipCheckReport rep = Check(Write("quaternion.glb", glb));
  EXPECT_EQ(rep.off_unit_quaternions, 2);
  EXPECT_NEAR(rep.max_quaternion_norm, 1.5, 1e-5);
  ASSERT_EQ(Count(rep, "quaternion_norm"), 2);
  const CheckIssue* warn = First(rep, "quaternion_norm");
  ASSERT_NE(warn, nullptr);
  EXPECT_EQ(warn->severity, IssueSeverity::kWarning);
  EXPECT_EQ(warn->frame, 3);
  EXPECT_NE(warn->message.find("'" + node + "' rotation) key 3"), std::string::npos) << warn->message;
  EXPECT_NE(warn->message.find("norm 1.010000"), std::string::npos) << warn->message;
  const CheckIssue& error = rep.issues[static_cast<size_t>(warn - rep.issues.data()) + 1];
  EXPECT_EQ(error.severity, IssueSeverity::kError);
  EXPECT_EQ(error.frame, 5);
  EXPECT_NE(error.message.find("norm 1.500000"), std::string::npos) << error.message;
  EXPECT_EQ(rep.num_errors(), 1);

  // Within the tolerance only: plays, so it passes unless strict.
  const ClipCheckReport soft = Check(Write("quaternion_soft.glb", ScaleRotationKey(Glb(r, Standing(r, 30)), 3, 1.01f, &node)));
  EXPECT_TRUE(soft.Passed(false));
  EXPECT_FALSE(soft.Passed(true));
}

TEST(ClipCheck, FlipAtAKnownFrameIsCountedAndNamed) {
  const Rig r;
  rig::Clip clip = Standing(r, 60);
  const int elbow = r.Joint(R::kLeftElbow);
  for (int f = 20; f < 23; ++f) {
    Eigen::Quaterniond& q = clip.poses[static_cast<size_t>(f)].local_rotations[static_cast<size_t>(elbow)];
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()));
  }
  for (const std::string name : {"flip.bvh", "flip.glb"}) {
    const ClipCheckReport rep = Check(Write(name, name.ends_with(".bvh") ? Bvh(r, clip) : Glb(r, clip)));
    EXPECT_EQ(rep.flips, 2) << name;  // at 20 and back at 23
    EXPECT_EQ(rep.frames_with_flips, 2);
    const CheckIssue* first = First(rep, "flip");
    ASSERT_NE(first, nullptr);
    EXPECT_EQ(first->frame, 20);
    EXPECT_EQ(first->severity, IssueSeverity::kWarning);
    const std::string elbow_name = rep.joint_names[static_cast<size_t>(std::find(rep.joint_names.begin(), rep.joint_names.end(), "LeftForeArm") - rep.joint_names.begin())];
    EXPECT_NE(first->message.find("frame 20: joint '" + elbow_name + "' turns 1"), std::string::npos) << first->message;
    EXPECT_TRUE(rep.Passed(false));
    EXPECT_FALSE(rep.Passed(true));
  }
}

TEST(ClipCheck, SlidingFootGivesItsSlideAndSkatingShare) {
  const Rig r;
  // Still for 10 frames, sliding 1 m/s along X for 30 frames (1 m), still again for 10.
  const rig::Clip clip = Standing(r, 50, [](int f) { return std::clamp(f - 10, 0, 30) / 30.0; });
  for (const std::string name : {"slide.bvh", "slide.glb"}) {
    const ClipCheckReport rep = Check(Write(name, name.ends_with(".bvh") ? Bvh(r, clip) : Glb(r, clip)));
    ASSERT_TRUE(rep.feet.checked) << rep.feet.why_not;
    EXPECT_EQ(rep.feet.contacts, 2) << name;  // each foot down the whole clip
    EXPECT_EQ(rep.feet.contact_frames, 100);
    EXPECT_NEAR(rep.feet.mean_slide_m, 1.0, 1e-3) << name;
    EXPECT_NEAR(rep.feet.max_slide_m, 1.0, 1e-3);
    EXPECT_NEAR(rep.feet.skating_share, 0.6, 1e-9);  // 30 sliding frames of 50, both feet
    const CheckIssue* skate = First(rep, "skating");
    ASSERT_NE(skate, nullptr) << FormatClipCheckText(rep);
    EXPECT_EQ(skate->frame, 11);
    EXPECT_NE(skate->message.find("60.0 % of contact frames"), std::string::npos) << skate->message;
    EXPECT_NE(skate->message.find("mean slide 100.0 cm"), std::string::npos) << skate->message;
    EXPECT_TRUE(rep.Passed(false));
  }
  // A slide below the per-frame threshold (2.5 cm per 1/20 s = 0.5 m/s) is no skating.
  const rig::Clip slow = Standing(r, 50, [](int f) { return 0.4 * f / 30.0; });
  const ClipCheckReport rep = Check(Write("slow.bvh", Bvh(r, slow)));
  EXPECT_DOUBLE_EQ(rep.feet.skating_share, 0);
  EXPECT_NEAR(rep.feet.mean_slide_m, 0.4 * 49 / 30, 1e-3);
}

TEST(ClipCheck, GroundAwayFromTheOriginIsAWarning) {
  const Rig r;
  const rig::Clip clip = Standing(r, 30);
  rig::Clip up = clip;
  for (rig::Pose& p : up.poses) p.root_translation.y() += 0.12;
  const ClipCheckReport rep = Check(Write("floating.bvh", Bvh(r, up)));
  EXPECT_NEAR(rep.feet.ground_m, 0.12, 1e-4);
  EXPECT_DOUBLE_EQ(rep.feet.contact_share, 1);  // against the estimated ground
  const CheckIssue* offset = First(rep, "ground_offset");
  ASSERT_NE(offset, nullptr);
  EXPECT_NE(offset->message.find("12.0 cm above"), std::string::npos);
}

TEST(ClipCheck, FilesThatAreNoClipAreErrorsNamingThem) {
  for (const auto& [name, bytes, what] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"notes.txt", "hello, this is not a clip\n", "not a clip: neither a BVH"},
           {"empty.bvh", "", "empty file"},
           {"other.gltf", "{\"hello\": 1}", "not a readable glTF"},
           {"broken.bvh", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n", "broken.bvh:"},
       }) {
    const auto path = Write(name, bytes);
    auto rep = CheckClipFile(path);
    ASSERT_FALSE(rep.ok()) << name;
    EXPECT_NE(rep.status().message().find(name), std::string::npos) << rep.status().message();
    EXPECT_NE(rep.status().message().find(what), std::string::npos) << rep.status().message();
  }
  auto missing = CheckClipFile(Dir() / "missing.bvh");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

TEST(ClipCheck, OptionsAreValidated) {
  ClipCheckOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.quaternion_error = 1e-4;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(CheckClipFile(Dir() / "whatever.bvh", o).status().code(), StatusCode::kInvalidArgument);
}

TEST(ClipCheck, JsonReportCarriesTheFigures) {
  const Rig r;
  const ClipCheckReport rep = Check(Write("json.bvh", Bvh(r, Standing(r, 50, [](int f) { return std::clamp(f - 10, 0, 30) / 30.0; }))));
  const nlohmann::json j = nlohmann::json::parse(FormatClipCheckJson(rep));
  EXPECT_EQ(j["frames"], 50);
  EXPECT_EQ(j["passed"], true);
  EXPECT_NEAR(j["feet"]["mean_slide_m"].get<double>(), 1.0, 1e-3);
  EXPECT_EQ(j["issues"][0]["code"], "skating");
  EXPECT_EQ(nlohmann::json::parse(FormatClipCheckJson(rep, true))["passed"], false);
}

// ---- the command ----

TEST(CheckCli, ExitCodesAndMessages) {
  const Rig r;
  const auto clean = Write("cli_clean.bvh", Bvh(r, Standing(r, 40)));
  test::CliResult ok = test::RunCli("check " + clean.string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("frames: 40 at 30.00 fps"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("OK: 0 errors, 0 warnings"), std::string::npos) << ok.output;

  test::CliResult quiet = test::RunCli("check -q " + clean.string());
  EXPECT_EQ(quiet.exit_code, 0);
  EXPECT_EQ(quiet.output, "");

  test::CliResult json = test::RunCli("check --format json " + clean.string());
  EXPECT_EQ(json.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(json.output)["frames"], 40);

  std::vector<std::string> lines = Lines(Bvh(r, Standing(r, 40)));
  const size_t at = FrameLine(lines, 12);
  lines[at].replace(0, lines[at].find(' '), "NaN");
  const auto nan = Write("cli_nan.bvh", Join(lines));
  test::CliResult bad = test::RunCli("check -q " + nan.string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("cli_nan.bvh:" + std::to_string(at + 1) + ": frame 12: joint"), std::string::npos) << bad.output;

  const std::string glb = Glb(r, Standing(r, 20));
  const auto cut = Write("cli_cut.glb", glb.substr(0, 100));
  test::CliResult truncated = test::RunCli("check " + cut.string());
  EXPECT_EQ(truncated.exit_code, 1);
  EXPECT_NE(truncated.output.find("geomocap check: error: " + cut.string() + ": truncated GLB"), std::string::npos) << truncated.output;

  const auto slide = Write("cli_slide.bvh", Bvh(r, Standing(r, 50, [](int f) { return std::clamp(f - 10, 0, 30) / 30.0; })));
  EXPECT_EQ(test::RunCli("check -q " + slide.string()).exit_code, 0);
  test::CliResult strict = test::RunCli("check -q --strict " + slide.string());
  EXPECT_EQ(strict.exit_code, 1);
  EXPECT_NE(strict.output.find("warning: the feet skate"), std::string::npos) << strict.output;

  EXPECT_EQ(test::RunCli("check").exit_code, 2);
  EXPECT_EQ(test::RunCli("check --format xml " + clean.string()).exit_code, 2);
  EXPECT_EQ(test::RunCli("check --flip-deg -5 " + clean.string()).exit_code, 2);
  test::CliResult no_file = test::RunCli("check " + (Dir() / "nope.glb").string());
  EXPECT_EQ(no_file.exit_code, 1);
  EXPECT_NE(no_file.output.find("nope.glb: no such file"), std::string::npos);
}

TEST(CheckCli, KhronosValidatorRunsWhenInstalledAndIsSkippedWhenNot) {
  const Rig r;
  const auto glb = Write("cli_validator.glb", Glb(r, Standing(r, 20)));
  ::setenv("GEOMOCAP_GLTF_VALIDATOR", (Dir() / "no_such_validator").c_str(), 1);
  test::CliResult skipped = test::RunCli("check " + glb.string());
  ::unsetenv("GEOMOCAP_GLTF_VALIDATOR");
  EXPECT_EQ(skipped.exit_code, 0) << skipped.output;
  EXPECT_NE(skipped.output.find("Khronos validator: not installed (skipped)"), std::string::npos) << skipped.output;

  const bool installed = std::filesystem::exists(std::filesystem::path(GEOMOCAP_SOURCE_DIR) / "tests/js/node_modules/gltf-validator/package.json") &&
                         std::system("command -v node >/dev/null 2>&1") == 0;
  if (!installed) GTEST_SKIP() << "node or tests/js/node_modules/gltf-validator absent (scripts/setup.sh installs them): validator run not tested";
  test::CliResult ran = test::RunCli("check " + glb.string());
  EXPECT_EQ(ran.exit_code, 0) << ran.output;
  EXPECT_NE(ran.output.find("Khronos validator: 0 errors, 0 warnings"), std::string::npos) << ran.output;

  // A non-unit quaternion is what the validator flags too (ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION), as an error.
  std::string node;
  const auto quat = Write("cli_quaternion.glb", ScaleRotationKey(Glb(r, Standing(r, 20)), 2, 1.5f, &node));
  test::CliResult flagged = test::RunCli("check " + quat.string());
  EXPECT_EQ(flagged.exit_code, 1);
  EXPECT_NE(flagged.output.find("Khronos validator ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION"), std::string::npos) << flagged.output;
}

// ---- real files ----

TEST(ClipCheckReal, CmuBvh) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto path = test::SharedDataDir() / "mocap/cmu/cmu_12_01_walk.bvh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  const ClipCheckReport rep = Check(path);
  EXPECT_EQ(rep.frames, 524);
  EXPECT_EQ(rep.non_finite, 0);
  EXPECT_EQ(rep.num_errors(), 0) << FormatClipCheckText(rep);
  ASSERT_TRUE(rep.feet.checked) << rep.feet.why_not;
  EXPECT_EQ(rep.feet.up, Eigen::Vector3d::UnitY());
  EXPECT_GT(rep.feet.contact_share, 0.5);  // a walk: a foot down most of the time
  EXPECT_LT(std::abs(rep.feet.ground_m), 0.1);
  std::printf("%s", FormatClipCheckText(rep).c_str());
}

TEST(ClipCheckReal, KhronosCesiumMan) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const auto path = test::SharedDataDir() / "avatars/khronos/CesiumMan/CesiumMan.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  const ClipCheckReport rep = Check(path);
  EXPECT_EQ(rep.format, "glb");
  EXPECT_EQ(rep.skins, 1);
  EXPECT_GE(rep.animations, 1);
  EXPECT_GT(rep.frames, 1);
  EXPECT_EQ(rep.non_finite, 0);
  EXPECT_GT(rep.rotation_keys, 0);
  EXPECT_EQ(rep.num_errors(), 0) << FormatClipCheckText(rep);
  std::printf("%s", FormatClipCheckText(rep).c_str());
}

}  // namespace
}  // namespace geomocap::check
