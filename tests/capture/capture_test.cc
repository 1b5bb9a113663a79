// `geomocap capture` end to end on a rendered walk (tests/capture/CMakeLists.txt makes it):
// the files it writes are read back by our readers and assimp, every target preset stands
// the subject upright at its height on the ground, and bad inputs give a clear error and no
// file, or (a person who leaves) a valid clip of the frames that had one and a report that
// says so.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../cli/cli_runner.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/pipeline/roundtrip.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"

extern char** environ;

namespace geomocap {
namespace {

namespace fs = std::filesystem;
using test::RunCli;

constexpr int kFrames = 90;  // tests/capture/CMakeLists.txt renders this many
constexpr double kHeightM = 1.75;

fs::path Sequence() { return CAPTURE_SEQUENCE_DIR; }

std::string FrontArgs() {
  return (Sequence() / "front/video.avi").string() + " --background " + (Sequence() / "front/background.png").string();
}

std::string TwoViewArgs() {
  return FrontArgs() + " --side " + (Sequence() / "side/video.avi").string() + " --side-background " +
         (Sequence() / "side/background.png").string();
}

// Per frame, the highest and the lowest point of the skeleton (joints and End Sites) along
// `up`, in metres.
struct Extent {
  std::vector<double> top, bottom;
};

Extent UpExtent(const rig::Clip& clip, const Eigen::Vector3d& up, double units_per_metre) {
  Extent e;
  std::vector<Eigen::Isometry3d> w(clip.skeleton.joints.size());
  for (const rig::Pose& p : clip.poses) {
    EXPECT_TRUE(rig::ComputeWorldTransforms(clip.skeleton, p, w));
    double hi = -1e9, lo = 1e9;
    for (size_t j = 0; j < w.size(); ++j) {
      std::vector<Eigen::Vector3d> points = {w[j].translation()};
      if (clip.skeleton.joints[j].end_site) points.push_back(w[j] * *clip.skeleton.joints[j].end_site);
      for (const Eigen::Vector3d& x : points) {
        hi = std::max(hi, x.dot(up) / units_per_metre);
        lo = std::min(lo, x.dot(up) / units_per_metre);
      }
    }
    e.top.push_back(hi);
    e.bottom.push_back(lo);
  }
  return e;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(Capture, WritesFilesOurReadersAndAssimpRead) {
  const fs::path dir = test::MakeTempDir("capture_files");
  const auto r = RunCli("capture " + TwoViewArgs() + " -o " + (dir / "clip.bvh").string() + " --glb " + (dir / "clip.glb").string() +
                        " --confidence " + (dir / "conf.csv").string() + " --foot-lock always --report " + (dir / "report.json").string() +
                        // The figures below were measured on WHT's masks (gauss's, closer to the
                        // truth, 0.990 against 0.988 IoU, leave this clip no foot contact to lock).
                        " --method wht --overlay " +
                        (dir / "overlay.avi").string() + " --contact-sheet " + (dir / "sheet.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("capture: 90 frames (two views)"), std::string::npos) << r.output;

  auto bvh = rig::ReadBvh(dir / "clip.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.status().message();
  EXPECT_EQ(bvh->clip.num_frames(), kFrames);
  EXPECT_NEAR(bvh->clip.frame_rate_hz(), 30.0, 1e-3);

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile((dir / "clip.bvh").string(), 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumAnimations, 1u);
  EXPECT_EQ(scene->mAnimations[0]->mNumChannels, bvh->clip.skeleton.joints.size());
  EXPECT_EQ(scene->mAnimations[0]->mChannels[0]->mNumRotationKeys, static_cast<unsigned>(kFrames));

  auto glb = exporters::ReadGltfClip(dir / "clip.glb");
  ASSERT_TRUE(glb.ok()) << glb.status().message();
  EXPECT_EQ(glb->clip.num_frames(), kFrames);
  // glTF is Y up in metres: the subject stands on the ground at their height.
  const Extent e = UpExtent(glb->clip, Eigen::Vector3d::UnitY(), 1.0);
  EXPECT_NEAR(Median(e.top), kHeightM, 0.10);
  EXPECT_NEAR(Median(e.bottom), 0.0, 0.05);

  std::ifstream report_file(dir / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["frames"], kFrames);
  EXPECT_EQ(report["views"], 2);
  ASSERT_EQ(report["per_frame"].size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(report["summary"]["silhouette_lost_frames"], 0);
  EXPECT_TRUE(report["cleanup"]["foot_locked"].get<bool>());
  // The fit measured against the images (no truth): measured 0.76 and 0.82 IoU, labels 1.4 %
  // of the height from the fitted body, 5 poor frames.
  EXPECT_GT(report["summary"]["silhouette_iou_median"].get<double>(), 0.65);
  EXPECT_GT(report["summary"]["side_silhouette_iou_median"].get<double>(), 0.65);
  EXPECT_LT(report["summary"]["label_distance_median_pct"].get<double>(), 3.0);
  EXPECT_LT(report["summary"]["poor_fit_frames"].get<int>(), 20);
  EXPECT_TRUE(report["per_frame"][10].contains("silhouette_iou"));
  EXPECT_NE(r.output.find("capture: fit against the images: silhouette IoU median"), std::string::npos) << r.output;

  cv::VideoCapture overlay((dir / "overlay.avi").string());
  ASSERT_TRUE(overlay.isOpened());
  EXPECT_EQ(static_cast<int>(overlay.get(cv::CAP_PROP_FRAME_COUNT)), kFrames);
  const cv::Mat sheet = cv::imread((dir / "sheet.png").string());
  EXPECT_GT(sheet.cols, 480);

  std::ifstream conf(dir / "conf.csv");
  std::string header;
  std::getline(conf, header);
  EXPECT_EQ(header.rfind("frame,", 0), 0u) << header;
  fs::remove_all(dir);
}

TEST(Capture, EveryPresetStandsUprightAtTheSubjectsHeight) {
  const fs::path dir = test::MakeTempDir("capture_presets");
  for (const std::string preset : {"blender", "unity", "unreal", "mixamo", "three"}) {
    const fs::path out = dir / (preset + ".bvh");
    const auto r = RunCli("capture -q " + FrontArgs() + " --target " + preset + " -o " + out.string());
    ASSERT_EQ(r.exit_code, 0) << preset << ": " << r.output;
    auto bvh = rig::ReadBvh(out);
    ASSERT_TRUE(bvh.ok()) << preset << ": " << bvh.status().message();
    const exporters::TargetPreset* p = exporters::FindTargetPreset(preset);
    ASSERT_NE(p, nullptr);
    const Extent e = UpExtent(bvh->clip, p->axes.up, p->axes.units_per_metre);
    // The head top at the subject's height above the ground (one camera: the depth is the
    // body model's, the height is seen), the feet on it.
    EXPECT_NEAR(Median(e.top), kHeightM, 0.10) << preset;
    EXPECT_NEAR(Median(e.bottom), 0.0, 0.05) << preset;
  }
  fs::remove_all(dir);
}

TEST(Capture, RetargetsOntoARigFile) {
  const fs::path dir = test::MakeTempDir("capture_rig");
  const fs::path rig = test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh";
  const auto r = RunCli("capture -q " + FrontArgs() + " --target " + rig.string() + " -o " + (dir / "on_cmu.bvh").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto bvh = rig::ReadBvh(dir / "on_cmu.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.status().message();
  auto source = rig::ReadBvh(rig);
  ASSERT_TRUE(source.ok());
  EXPECT_EQ(bvh->clip.num_frames(), kFrames);
  // The target's joints, its End Sites as leaf joints (export_skeleton.h).
  size_t ends = 0;
  for (const rig::Joint& j : source->clip.skeleton.joints) ends += j.end_site ? 1u : 0u;
  EXPECT_EQ(bvh->clip.skeleton.joints.size(), source->clip.skeleton.joints.size() + ends);
  fs::remove_all(dir);
}

// --fbx, --dae and --tpose beside the BVH and GLB: the same skeleton and clip in each (assimp
// reads every joint by name at the BVH's positions), the BVH's frame 0 the rest pose, and
// stderr and the report naming each file's axes and unit for the preset (unreal: Z up, facing
// +Y, centimetres for the BVH; the FBX in centimetres too).
TEST(Capture, WritesFbxColladaAndATPoseAndNamesTheirAxesAndUnits) {
  const fs::path dir = test::MakeTempDir("capture_scenes");
  const auto r = RunCli("capture " + FrontArgs() + " --target unreal --tpose -o " + (dir / "clip.bvh").string() + " --glb " +
                        (dir / "clip.glb").string() + " --fbx " + (dir / "clip.fbx").string() + " --dae " + (dir / "clip.dae").string() +
                        " --report " + (dir / "report.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("clip.bvh: +Z up, facing +Y, in centimetres (the unreal preset"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("clip.fbx: +Y up, facing +Z, in centimetres, its timeline at 30 fps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("clip.glb: +Y up, facing +Z, in metres"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("clip.dae: +Y up, facing +Z, in metres"), std::string::npos) << r.output;
  std::ifstream report_file(dir / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  ASSERT_EQ(report["outputs"].size(), 4u);
  EXPECT_EQ(report["outputs"][0]["format"], "bvh");
  EXPECT_EQ(report["outputs"][0]["up"], "+Z");
  EXPECT_EQ(report["outputs"][0]["forward"], "+Y");
  EXPECT_EQ(report["outputs"][0]["unit"], "cm");
  EXPECT_EQ(report["outputs"][0]["target"], "unreal");
  EXPECT_EQ(report["outputs"][2]["format"], "fbx");
  EXPECT_EQ(report["outputs"][2]["unit"], "cm");
  // The BVH: the rest T-pose first, then the clip.
  auto bvh = rig::ReadBvh(dir / "clip.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.status().message();
  ASSERT_EQ(bvh->clip.num_frames(), kFrames + 1);
  for (const Eigen::Quaterniond& q : bvh->clip.poses[0].local_rotations) EXPECT_LT(q.angularDistance(Eigen::Quaterniond::Identity()), 1e-9);
  // The FBX, the Collada and the GLB through assimp: every BVH joint by name, at the BVH's
  // place (unreal's Z up, centimetres, mapped back to Y up metres), every ninth frame.
  Eigen::Matrix3d to_ours;  // unreal's axes -> ours: Z up -> Y, Y forward -> Z, X = up x forward -> -X
  to_ours << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  for (const auto& [file, metres_per_unit] : {std::pair{"clip.fbx", 0.01}, {"clip.dae", 1.0}, {"clip.glb", 1.0}}) {
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile((dir / file).string(), 0);
    ASSERT_NE(scene, nullptr) << file << ": " << importer.GetErrorString();
    ASSERT_EQ(scene->mNumAnimations, 1u) << file;
    const aiAnimation* a = scene->mAnimations[0];
    EXPECT_NEAR(a->mDuration / a->mTicksPerSecond, (kFrames - 1) / 30.0, 1e-4) << file;
    std::vector<Eigen::Isometry3d> w(bvh->clip.skeleton.joints.size());
    double worst = 0;
    for (int f = 0; f < kFrames; f += 9) {
      rig::ComputeWorldTransforms(bvh->clip.skeleton, bvh->clip.poses[static_cast<size_t>(f + 1)], w);
      std::map<std::string, Eigen::Vector3d> got;
      const double seconds = f / 30.0;
      auto visit = [&](auto&& self, const aiNode* node, const aiMatrix4x4& parent) -> void {
        aiMatrix4x4 local = node->mTransformation;
        for (unsigned c = 0; c < a->mNumChannels; ++c) {
          const aiNodeAnim* ch = a->mChannels[c];
          if (ch->mNodeName != node->mName) continue;
          auto key = [&](const auto* keys, unsigned n) {
            unsigned best = 0;
            for (unsigned k = 0; k < n; ++k) {
              if (std::abs(keys[k].mTime / a->mTicksPerSecond - seconds) < std::abs(keys[best].mTime / a->mTicksPerSecond - seconds)) best = k;
            }
            return keys[best].mValue;
          };
          aiVector3D scale, position;
          aiQuaternion rotation;
          local.Decompose(scale, rotation, position);
          if (ch->mNumPositionKeys > 0) position = key(ch->mPositionKeys, ch->mNumPositionKeys);
          if (ch->mNumRotationKeys > 0) rotation = key(ch->mRotationKeys, ch->mNumRotationKeys);
          local = aiMatrix4x4(scale, rotation, position);
        }
        const aiMatrix4x4 world = parent * local;
        got[node->mName.C_Str()] = Eigen::Vector3d(world.a4, world.b4, world.c4);
        for (unsigned c = 0; c < node->mNumChildren; ++c) self(self, node->mChildren[c], world);
      };
      visit(visit, scene->mRootNode, aiMatrix4x4());
      for (size_t j = 0; j < w.size(); ++j) {
        const std::string& name = bvh->clip.skeleton.joints[j].name;
        ASSERT_TRUE(got.count(name)) << file << ": no joint " << name;
        worst = std::max(worst, (metres_per_unit * got[name] - to_ours * w[j].translation() / 100).norm());
      }
    }
    std::printf("%s: every BVH joint by name, within %.2g m of the BVH's\n", file, worst);
    EXPECT_LT(worst, 1e-3) << file;
  }
  // A rig file as the target: there is nothing for --fbx to write.
  const auto rig_target = RunCli("capture -q " + FrontArgs() + " --target " + (test::SourceDir() / "tests/data/bvh/cmu_131_01_first6.bvh").string() +
                                 " --fbx " + (dir / "no.fbx").string());
  EXPECT_EQ(rig_target.exit_code, 2) << rig_target.output;
  EXPECT_NE(rig_target.output.find("--fbx, --dae and --tpose write our rig"), std::string::npos) << rig_target.output;
  EXPECT_FALSE(fs::exists(dir / "no.fbx"));
  // --tpose without a BVH: nothing would hold the rest pose.
  const auto no_bvh = RunCli("capture -q " + FrontArgs() + " --tpose --glb " + (dir / "no.glb").string());
  EXPECT_EQ(no_bvh.exit_code, 2) << no_bvh.output;
  EXPECT_NE(no_bvh.output.find("--tpose adds the rest pose to the BVH"), std::string::npos) << no_bvh.output;
  EXPECT_FALSE(fs::exists(dir / "no.glb"));
  fs::remove_all(dir);
}

TEST(Capture, PersonLeavingMidwayGivesTheFramesWithAPersonAndSaysSo) {
  // 60 frames of the walk, then 30 of the empty room: an image sequence like any other input.
  const fs::path dir = test::MakeTempDir("capture_leaves");
  const fs::path frames = dir / "frames";
  fs::create_directories(frames);
  char name[64];
  for (int f = 0; f < kFrames; ++f) {
    std::snprintf(name, sizeof name, "frame_%05d.png", f);
    const fs::path from = f < 60 ? Sequence() / "front/frames" / name : Sequence() / "front/background.png";
    fs::copy_file(from, frames / name);
  }
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const auto r = RunCli("capture -q " + frames.string() + " --background " + (Sequence() / "front/background.png").string() + " -o " +
                        (out / "clip.bvh").string() + " --report " + (out / "report.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Quiet, yet the lost frames are reported.
  EXPECT_NE(r.output.find("silhouette lost in 30"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no person in frames 60-89"), std::string::npos) << r.output;
  auto bvh = rig::ReadBvh(out / "clip.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.status().message();
  EXPECT_EQ(bvh->clip.num_frames(), 60);
  std::ifstream report_file(out / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["summary"]["silhouette_lost_frames"], 30);
  EXPECT_EQ(report["per_frame"][75]["flags"][0], "front_silhouette_lost");
  fs::remove_all(dir);
}

TEST(Capture, BadInputsFailClearlyAndLeaveNothing) {
  const fs::path dir = test::MakeTempDir("capture_bad");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const std::string outputs = " -o " + (out / "clip.bvh").string() + " --glb " + (out / "clip.glb").string() + " --report " +
                              (out / "report.json").string() + " --overlay " + (out / "overlay.avi").string();
  // A video whose bytes after the header are garbage.
  {
    // By size, not through istreambuf_iterator (GCC 12 warns falsely of a null dereference there).
    std::ifstream in(Sequence() / "front/video.avi", std::ios::binary | std::ios::ate);
    std::string bytes(static_cast<size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
    in.seekg(0);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    for (size_t i = 64; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 7919) & 0xff);
    std::ofstream(dir / "corrupt.avi", std::ios::binary) << bytes;
  }
  auto r = RunCli("capture " + (dir / "corrupt.avi").string() + outputs);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("corrupt.avi"), std::string::npos) << r.output;
  EXPECT_EQ(test::CountFiles(out), 0u) << r.output;

  // Not a video at all.
  std::ofstream(dir / "notes.mp4") << "this is not a video\n";
  r = RunCli("capture " + (dir / "notes.mp4").string() + outputs);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("notes.mp4"), std::string::npos) << r.output;
  EXPECT_EQ(test::CountFiles(out), 0u);

  // The empty room only: nobody to capture.
  const fs::path empty = dir / "empty";
  fs::create_directories(empty);
  for (int f = 0; f < 10; ++f) fs::copy_file(Sequence() / "front/background.png", empty / ("frame_" + std::to_string(f) + ".png"));
  r = RunCli("capture " + empty.string() + " --background " + (Sequence() / "front/background.png").string() + outputs);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no person was found in any of its 10 frames"), std::string::npos) << r.output;
  EXPECT_EQ(test::CountFiles(out), 0u);

  // A background plate of another size; a missing one; an output folder that does not exist.
  cv::imwrite((dir / "small.png").string(), cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0)));
  r = RunCli("capture " + (Sequence() / "front/video.avi").string() + " --background " + (dir / "small.png").string() + outputs);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("small.png': size 10x10 differs"), std::string::npos) << r.output;
  r = RunCli("capture " + FrontArgs() + " -o " + (dir / "no/such/folder/clip.bvh").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no/such/folder"), std::string::npos) << r.output;
  EXPECT_EQ(test::CountFiles(out), 0u);

  // Usage: no output, a wrong extension, an unknown target.
  EXPECT_EQ(RunCli("capture " + FrontArgs()).exit_code, 2);
  r = RunCli("capture " + FrontArgs() + " -o " + (out / "clip.txt").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = RunCli("capture " + FrontArgs() + " --target maya -o " + (out / "clip.bvh").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("neither a preset"), std::string::npos) << r.output;
  EXPECT_EQ(test::CountFiles(out), 0u);
  fs::remove_all(dir);
}

TEST(Capture, InterruptLeavesNoOutput) {
  const fs::path dir = test::MakeTempDir("capture_interrupt");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  std::vector<std::string> args = {GEOMOCAP_CLI, "capture", "-q", (Sequence() / "front/video.avi").string(),
                                   "--side", (Sequence() / "side/video.avi").string(),
                                   "--background", (Sequence() / "front/background.png").string(),
                                   "--side-background", (Sequence() / "side/background.png").string(),
                                   "-o", (out / "clip.bvh").string(), "--glb", (out / "clip.glb").string(),
                                   "--overlay", (out / "overlay.avi").string(), "--report", (out / "report.json").string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, GEOMOCAP_CLI, nullptr, nullptr, argv.data(), environ), 0);
  // Under way once its temporary outputs exist (they are opened before the first frame).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (test::CountFiles(out) < 4 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  // 130 when stopped mid-run; a machine fast enough to finish first gives 0 and its outputs.
  if (WEXITSTATUS(status) == 0) {
    EXPECT_TRUE(fs::exists(out / "clip.bvh"));
  } else {
    EXPECT_EQ(WEXITSTATUS(status), 130);
    EXPECT_EQ(test::CountFiles(out), 0u) << "a partial or temporary file was left";
  }
  fs::remove_all(dir);
}

TEST(Roundtrip, JumpingJacksComeBackWithinTheirMeasuredError) {
  // Two views of the rig's own motion (docs/ACCURACY.md: the hand and toe tips about 5-6 cm
  // off in 3D, 1.6 % of the height in the image plane): a regression fails these bounds.
  auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
  auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
  ASSERT_TRUE(rig.ok() && map.ok());
  pipeline::RoundtripOptions o;
  o.render.motion = "jumping_jacks";
  o.render.views = synth::ViewSet::kBoth;
  o.render.camera.image_size = cv::Size(320, 240);
  o.render.num_frames = 60;
  auto r = pipeline::RunRoundtrip(o, *rig, *map);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->frames, 60);
  EXPECT_EQ(r->frames_lost, 0);
  ASSERT_EQ(r->rows.size(), 5u);
  for (const auto& row : r->rows) std::printf("%s: median %.2f %s\n", row.what.c_str(), row.median, row.unit.c_str());
  EXPECT_LT(r->rows[0].median, 3.0) << "end effectors 2D, % height";
  EXPECT_LT(r->rows[1].median, 9.0) << "end effectors 3D, cm";
  EXPECT_LT(r->rows[2].median, 9.0) << "elbows and knees 3D, cm";
  EXPECT_GT(r->rows[1].median, 0.0);
  const std::string md = pipeline::FormatRoundtripMarkdown(*r, "jumping jacks");
  EXPECT_NE(md.find("| end effectors 3D | cm |"), std::string::npos) << md;
}

TEST(Roundtrip, TruthLabelsSplitTheErrorBetweenLabelsAndFit) {
  // The fit given every true tip (RoundtripOptions::Labels::kTruthAll) on the two views of
  // the test above: measured 3.5 cm in 3D against the tracked labels' 5.2 (docs/ACCURACY.md,
  // "Pose fit against the images"). A relabelling that did nothing would stay at 5.2.
  auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
  auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
  ASSERT_TRUE(rig.ok() && map.ok());
  pipeline::RoundtripOptions o;
  o.render.motion = "jumping_jacks";
  o.render.views = synth::ViewSet::kBoth;
  o.render.camera.image_size = cv::Size(320, 240);
  o.render.num_frames = 60;
  o.labels = pipeline::RoundtripOptions::Labels::kTruthAll;
  auto r = pipeline::RunRoundtrip(o, *rig, *map);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->rows.size(), 5u);
  EXPECT_LT(r->rows[1].median, 4.5) << "end effectors 3D, cm";
  EXPECT_LT(r->rows[0].median, 2.5) << "end effectors 2D, % height";
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

TEST(Roundtrip, ClipIsByteForByteWhatCaptureMakesOfTheSameVideo) {
  // roundtrip renders, then captures its video with pipeline::Capture, as capture does: the two
  // commands on the same video and plates, with the same options, give the same BVH bytes.
  for (const bool side : {false, true}) {
    SCOPED_TRACE(side ? "two views" : "one view");
    const fs::path dir = test::MakeTempDir("roundtrip_is_capture");
    const fs::path render = dir / "render";
    auto r = RunCli(std::string("roundtrip --motion jumping_jacks --size 160x120 --frames 40 --fps 25 --smooth low") + (side ? " --side" : "") +
                    " --keep " + render.string() + " --clip " + (dir / "roundtrip.bvh").string() + " --out " + (dir / "table.md").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::string views = (render / "front/video.avi").string() + " --background " + (render / "front/background.png").string();
    if (side) views += " --side " + (render / "side/video.avi").string() + " --side-background " + (render / "side/background.png").string();
    r = RunCli("capture -q " + views + " --smooth low -o " + (dir / "capture.bvh").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string a = ReadBytes(dir / "roundtrip.bvh"), b = ReadBytes(dir / "capture.bvh");
    EXPECT_NE(a.find("Frames: 40"), std::string::npos);
    EXPECT_NE(a.find("Frame Time: 0.04"), std::string::npos);
    EXPECT_TRUE(a == b) << "the roundtrip's clip differs from the capture's (" << a.size() << " and " << b.size() << " bytes)";
    EXPECT_TRUE(fs::exists(dir / "table.md"));
    fs::remove_all(dir);
  }
}

TEST(Roundtrip, CommandLineNeedsOneMotion) {
  auto r = RunCli("roundtrip");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--motion NAME, --bvh FILE --map MAP or --sequence MANIFEST"), std::string::npos) << r.output;
  r = RunCli("roundtrip --bvh /no/such.bvh --map /no/such.json");
  EXPECT_EQ(r.exit_code, 1) << r.output;
}

}  // namespace
}  // namespace geomocap
