// geomocap track end to end: the bundled sample masks to a track with states that eval reads, an
// overlay as PNGs and as a video, profiles by name and by file, and bad inputs (exit code, the
// file or field named, nothing left behind).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "cli_runner.h"
#include "geomocap/eval/track_csv.h"
#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;
fs::path SampleMasks() { return test::SourceDir() / "examples" / "sample_masks" / "masks"; }

TEST(TrackCli, SampleMasksToTrackWithStatesAndOverlay) {
  const fs::path out = test::MakeTempDir("track-cli");
  const auto r = test::RunCli("track --masks " + SampleMasks().string() + " --out " + (out / "track.csv").string() +
                              " --overlay " + (out / "overlay").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("48 frames, profile biped_standing"), std::string::npos) << r.output;
  std::ifstream in(out / "track.csv");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "frame,label,x,y,intensity,state");
  long detected = 0, tracked = 0;
  while (std::getline(in, line)) {
    detected += line.ends_with(",detected") ? 1 : 0;
    tracked += line.ends_with(",tracked") ? 1 : 0;
  }
  // The first frame is detected; the capsule figures then move smoothly enough to be tracked.
  EXPECT_GE(detected, 5);
  EXPECT_GT(tracked, 10 * detected);
  auto track = eval::ReadTrackCsv(out / "track.csv");
  ASSERT_TRUE(track.ok()) << track.status().message();
  ASSERT_EQ(track->frames.size(), 48u);
  for (const auto& f : track->frames) {
    for (int k = 0; k < 5; ++k) EXPECT_TRUE(f.present[static_cast<size_t>(k)]) << "frame " << f.frame << " label " << k;
  }
  EXPECT_EQ(test::CountFiles(out / "overlay"), 48u);
  const cv::Mat picture = cv::imread((out / "overlay" / "track_00000.png").string());
  const cv::Mat mask = cv::imread((SampleMasks() / "mask_000.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(picture.empty());
  EXPECT_EQ(picture.size(), mask.size());
  fs::remove_all(out);
}

// The 2D body model beside the track: 15 joints per frame, within the image, drawn on the
// overlay; a bad limits file is named and leaves nothing.
TEST(TrackCli, Pose2dJointsBesideTheTrack) {
  const fs::path out = test::MakeTempDir("track-cli-pose2d");
  const auto r = test::RunCli("track -q --masks " + SampleMasks().string() + " --out " + (out / "track.csv").string() +
                              " --pose2d " + (out / "pose.csv").string() + " --overlay " + (out / "overlay").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "pose.csv");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "frame,joint,x,y,held");
  long rows = 0, elbows = 0;
  const cv::Mat mask = cv::imread((SampleMasks() / "mask_000.png").string(), cv::IMREAD_GRAYSCALE);
  while (std::getline(in, line)) {
    ++rows;
    std::stringstream fields(line);
    std::string frame, joint, x, y, held;
    std::getline(fields, frame, ',');
    std::getline(fields, joint, ',');
    std::getline(fields, x, ',');
    std::getline(fields, y, ',');
    std::getline(fields, held, ',');
    elbows += joint == "left_elbow" ? 1 : 0;
    EXPECT_GT(std::stod(x), -0.25 * mask.cols) << line;
    EXPECT_LT(std::stod(x), 1.25 * mask.cols) << line;
    EXPECT_GT(std::stod(y), -0.25 * mask.rows) << line;
    EXPECT_LT(std::stod(y), 1.25 * mask.rows) << line;
  }
  EXPECT_EQ(rows, 48 * 15);
  EXPECT_EQ(elbows, 48);
  EXPECT_EQ(test::CountFiles(out / "overlay"), 48u);

  const fs::path bad = out / "limits.json";
  std::ofstream(bad) << R"({"version": 1, "cog_height": 0.55, "limbs": {}})";
  fs::create_directories(out / "empty");
  const auto b = test::RunCli("track -q --masks " + SampleMasks().string() + " --out " + (out / "empty" / "t.csv").string() +
                              " --pose2d " + (out / "empty" / "p.csv").string() + " --planar-limits " + bad.string());
  EXPECT_EQ(b.exit_code, 1) << b.output;
  EXPECT_NE(b.output.find("limits.json'.limbs.left_arm: missing"), std::string::npos) << b.output;
  EXPECT_EQ(test::CountFiles(out / "empty"), 0u);
  fs::remove_all(out);
}

// Two views to 3D points: rows with the documented columns; views of different lengths are an
// error that names both and writes nothing.
TEST(TrackCli, Track3dFromTwoViews) {
  const fs::path out = test::MakeTempDir("track3d-cli");
  // The sample figure as both views: not a real side view, but a synchronised pair.
  const auto r = test::RunCli("track3d -q --front " + SampleMasks().string() + " --side " + SampleMasks().string() + " --out " +
                              (out / "p.csv").string() + " --height 1.8");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "p.csv");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "frame,label,x,y,z,source");
  long rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_TRUE(line.ends_with(",both") || line.ends_with(",front") || line.ends_with(",side") || line.ends_with(",held")) << line;
  }
  EXPECT_GE(rows, 48 * 4);
  // The rig posed on the points: every joint of every frame, from two views and from one.
  for (const std::string& side : {" --side " + SampleMasks().string(), std::string()}) {
    const auto posed = test::RunCli("track3d -q --front " + SampleMasks().string() + side + " --out " + (out / "p2.csv").string() +
                                    " --pose3d " + (out / "j.csv").string());
    ASSERT_EQ(posed.exit_code, 0) << posed.output;
    std::ifstream joints(out / "j.csv");
    std::getline(joints, header);
    EXPECT_EQ(header, "frame,joint,x,y,z");
    long joint_rows = 0;
    std::string last;
    while (std::getline(joints, line)) ++joint_rows, last = line;
    EXPECT_EQ(joint_rows, 48 * 22) << side;  // 48 frames x the vitruvian rig's 22 joints
    EXPECT_TRUE(last.starts_with("47,right_toe,")) << last;
  }
  // A rig that does not load: named, nothing written.
  fs::create_directories(out / "none");
  const auto no_rig = test::RunCli("track3d -q --front " + SampleMasks().string() + " --out " + (out / "none" / "p.csv").string() +
                                   " --pose3d " + (out / "none" / "j.csv").string() + " --rig " + (out / "missing.json").string());
  EXPECT_EQ(no_rig.exit_code, 1) << no_rig.output;
  EXPECT_NE(no_rig.output.find("missing.json"), std::string::npos) << no_rig.output;
  EXPECT_EQ(test::CountFiles(out / "none"), 0u);
  // A swapped-in limit table naming a joint the rig lacks: named, nothing written.
  {
    std::ofstream table(out / "limits.json");
    table << R"({"version": 1, "joints": {"left_elbw": {"y": [-120, 0]}}})";
  }
  const auto bad_limits = test::RunCli("track3d -q --front " + SampleMasks().string() + " --out " + (out / "none" / "p.csv").string() +
                                       " --pose3d " + (out / "none" / "j.csv").string() + " --limits " + (out / "limits.json").string());
  EXPECT_EQ(bad_limits.exit_code, 1) << bad_limits.output;
  EXPECT_NE(bad_limits.output.find("joints.left_elbw: no such joint"), std::string::npos) << bad_limits.output;
  EXPECT_EQ(test::CountFiles(out / "none"), 0u);
  fs::create_directories(out / "short");
  for (int i = 0; i < 10; ++i) {
    const std::string name = "mask_00" + std::to_string(i) + ".png";
    fs::copy_file(SampleMasks() / name, out / "short" / name);
  }
  fs::create_directories(out / "empty");
  const auto bad = test::RunCli("track3d -q --front " + SampleMasks().string() + " --side " + (out / "short").string() + " --out " +
                                (out / "empty" / "p.csv").string());
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("48 front masks"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("10 side masks"), std::string::npos) << bad.output;
  EXPECT_EQ(test::CountFiles(out / "empty"), 0u);
  fs::remove_all(out);
}

// The posed rig as a BVH clip: one frame per mask (plus the T-pose), the preset's unit and up
// axis (the rest pose's head stands 1.75 m up, in centimetres for unreal, along Z), retarget
// names; a bad preset is a usage error that names the presets and writes nothing.
TEST(TrackCli, Track3dWritesABvhClipForEachPreset) {
  const fs::path out = test::MakeTempDir("track3d-bvh");
  for (const auto& [preset, up, unit] : {std::tuple{"blender", 1, 1.0}, std::tuple{"unreal", 2, 100.0}}) {
    const auto r = test::RunCli("track3d -q --front " + SampleMasks().string() + " --out " + (out / "p.csv").string() + " --bvh " +
                                (out / "c.bvh").string() + " --target " + preset + " --fps 8 --tpose");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto clip = rig::ReadBvh(out / "c.bvh");
    ASSERT_TRUE(clip.ok()) << clip.status().message();
    EXPECT_EQ(clip->clip.num_frames(), 49) << preset;
    EXPECT_NEAR(clip->clip.frame_time_s, 0.125, 1e-9);
    const rig::Skeleton& s = clip->clip.skeleton;
    EXPECT_EQ(s.joints[0].name, "Hips");
    ASSERT_GE(s.FindJoint("LeftForeArm"), 0);
    double top = 0;
    // The head top is a leaf joint, as in every format (export_skeleton.h).
    ASSERT_GE(s.FindJoint("HeadTop_End"), 0);
    for (int j = s.FindJoint("HeadTop_End"); j >= 0; j = s.joints[static_cast<size_t>(j)].parent) top += s.joints[static_cast<size_t>(j)].rest_offset[up];
    EXPECT_NEAR(top, 1.75 * unit, 1e-3 * unit) << preset;
  }
  fs::create_directories(out / "none");
  const auto bad = test::RunCli("track3d -q --front " + SampleMasks().string() + " --out " + (out / "none" / "p.csv").string() +
                                " --bvh " + (out / "none" / "c.bvh").string() + " --target maya");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("blender, unity, unreal, mixamo, three"), std::string::npos) << bad.output;
  EXPECT_EQ(test::CountFiles(out / "none"), 0u);
  // A BVH path that cannot be written fails before any work, naming it, and the points CSV
  // is not left alone either.
  const auto unwritable = test::RunCli("track3d -q --front " + SampleMasks().string() + " --out " + (out / "none" / "p.csv").string() +
                                       " --bvh " + (out / "missing-dir" / "c.bvh").string());
  EXPECT_EQ(unwritable.exit_code, 1) << unwritable.output;
  EXPECT_NE(unwritable.output.find("missing-dir"), std::string::npos) << unwritable.output;
  EXPECT_EQ(test::CountFiles(out / "none"), 0u);
  fs::remove_all(out);
}

// The posed rig as glTF: a GLB (or a .gltf and its .bin) that reads back with the BVH's frames
// and joints, the confidence sidecar one row a frame with one camera's levels, Collada and FBX
// beside them; a wrong extension or an unwritable path fails before any work and leaves
// nothing.
TEST(TrackCli, Track3dWritesGltfAndConfidence) {
  const fs::path out = test::MakeTempDir("track3d-gltf");
  const std::string front = "track3d -q --front " + SampleMasks().string() + " --fps 8 --out " + (out / "p.csv").string();
  const auto r = test::RunCli(front + " --bvh " + (out / "c.bvh").string() + " --glb " + (out / "c.glb").string() +
                              " --confidence " + (out / "c.confidence.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto glb = exporters::ReadGltfClip(out / "c.glb");
  ASSERT_TRUE(glb.ok()) << glb.status().message();
  auto bvh = rig::ReadBvh(out / "c.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.status().message();
  EXPECT_EQ(glb->clip.num_frames(), 48);
  EXPECT_NEAR(glb->clip.frame_time_s, 0.125, 1e-6);
  EXPECT_GE(glb->clip.skeleton.FindJoint("LeftForeArm"), 0);
  // The same motion: the head's world position in both files, every frame (BVH: blender
  // preset, metres, Y up, facing +Z: glTF's own axes).
  const int head_gltf = glb->clip.skeleton.FindJoint("Head"), head_bvh = bvh->clip.skeleton.FindJoint("Head");
  ASSERT_GE(head_gltf, 0);
  ASSERT_GE(head_bvh, 0);
  std::vector<Eigen::Isometry3d> wg(glb->clip.skeleton.joints.size()), wb(bvh->clip.skeleton.joints.size());
  for (int f = 0; f < 48; ++f) {
    ASSERT_TRUE(rig::ComputeWorldTransforms(glb->clip.skeleton, glb->clip.poses[static_cast<size_t>(f)], wg));
    ASSERT_TRUE(rig::ComputeWorldTransforms(bvh->clip.skeleton, bvh->clip.poses[static_cast<size_t>(f)], wb));
    EXPECT_LT((wg[static_cast<size_t>(head_gltf)].translation() - wb[static_cast<size_t>(head_bvh)].translation()).norm(), 1e-4) << f;
  }
  std::ifstream csv(out / "c.confidence.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("frame,time_s,Hips,", 0), 0u) << header;
  int rows = 0;
  bool halves = false;
  while (std::getline(csv, line)) {
    ++rows;
    halves = halves || line.find(",0.500") != std::string::npos;  // one camera: depth guessed
  }
  EXPECT_EQ(rows, 48);
  EXPECT_TRUE(halves);

  const auto gltf = test::RunCli(front + " --glb " + (out / "t.gltf").string() + " --reduce-keys 1 --dae " + (out / "t.dae").string() +
                                 " --fbx " + (out / "t.fbx").string());
  ASSERT_EQ(gltf.exit_code, 0) << gltf.output;
  EXPECT_TRUE(fs::exists(out / "t.bin"));
  EXPECT_GT(fs::file_size(out / "t.dae"), 10000u);
  EXPECT_GT(fs::file_size(out / "t.fbx"), 10000u);
  auto reduced = exporters::ReadGltfClip(out / "t.gltf", {.frame_rate_hz = 8});
  ASSERT_TRUE(reduced.ok()) << reduced.status().message();
  EXPECT_EQ(reduced->clip.num_frames(), 48);

  fs::create_directories(out / "none");
  for (const auto& [bad, says] : {std::pair<std::string, std::string>{" --glb " + (out / "none" / "c.fbx").string(), ".glb or .gltf"},
                                  {" --glb " + (out / "missing-dir" / "c.glb").string(), "missing-dir"},
                                  {" --confidence " + (out / "missing-dir" / "c.csv").string(), "missing-dir"},
                                  {" --fbx " + (out / "none" / "c.dae").string(), "must end in .fbx"},
                                  {" --dae " + (out / "missing-dir" / "c.dae").string(), "missing-dir"}}) {
    const auto r2 = test::RunCli("track3d -q --front " + SampleMasks().string() + " --out " + (out / "none" / "p.csv").string() + bad);
    EXPECT_EQ(r2.exit_code, 1) << bad << ": " << r2.output;
    EXPECT_NE(r2.output.find(says), std::string::npos) << r2.output;
    EXPECT_EQ(test::CountFiles(out / "none"), 0u) << bad;
  }
  fs::remove_all(out);
}

TEST(TrackCli, OverlayVideoAndProfileFile) {
  const fs::path out = test::MakeTempDir("track-cli-video");
  const std::string profile = (test::SourceDir() / "rigs" / "profiles" / "wheelchair.json").string();
  const auto r = test::RunCli("track -q --masks " + SampleMasks().string() + " --profile " + profile + " --out " +
                              (out / "t.csv").string() + " --overlay " + (out / "overlay.avi").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;
  cv::VideoCapture video((out / "overlay.avi").string());
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_COUNT)), 48);
  // The wheelchair profile labels no feet.
  std::ifstream in(out / "t.csv");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  EXPECT_EQ(text.find("_foot"), std::string::npos);
  EXPECT_NE(text.find("left_hand"), std::string::npos);
  fs::remove_all(out);
}

// Everything but the intensity column (rounded differently by the two files).
std::vector<std::string> LabelsOf(const fs::path& track) {
  std::ifstream in(track);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    const size_t a = line.find(',', line.find(',', line.find(',', line.find(',') + 1) + 1) + 1);
    rows.push_back(line.substr(0, a) + line.substr(line.rfind(',')));
  }
  return rows;
}

TEST(TrackCli, FromCandidatesAndMeasuresFilesLikeFromMasks) {
  const fs::path out = test::MakeTempDir("track-cli-files");
  const std::string masks = SampleMasks().string();
  ASSERT_EQ(test::RunCli("track -q --masks " + masks + " --out " + (out / "a.csv").string()).exit_code, 0);
  const auto f = test::RunCli("features -q --masks " + masks + " --out " + (out / "c.csv").string() + " --measures " +
                              (out / "m.csv").string());
  ASSERT_EQ(f.exit_code, 0) << f.output;
  std::ifstream m(out / "m.csv");
  std::string header;
  std::getline(m, header);
  EXPECT_EQ(header, "frame,cog_x,cog_y,height,head_limit_y,bottom_y,torso_angle_deg,torso_valid");
  const auto t = test::RunCli("track -q --candidates " + (out / "c.csv").string() + " --measures " + (out / "m.csv").string() +
                              " --out " + (out / "b.csv").string());
  ASSERT_EQ(t.exit_code, 0) << t.output;
  const auto a = LabelsOf(out / "a.csv"), b = LabelsOf(out / "b.csv");
  EXPECT_GT(a.size(), 200u);
  EXPECT_EQ(a, b);
  // Measures that do not belong to the candidates: the frame and both files named.
  std::ofstream(out / "short.csv") << header << "\n0,100,100,150,20,190,90,1\n";
  const auto bad = test::RunCli("track -q --candidates " + (out / "c.csv").string() + " --measures " +
                                (out / "short.csv").string() + " --out " + (out / "x.csv").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("short.csv: no row for frame 1"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(out / "x.csv"));
  std::ofstream(out / "nan.csv") << header << "\n0,nan,100,150,20,190,90,1\n";
  const auto nan = test::RunCli("track -q --candidates " + (out / "c.csv").string() + " --measures " +
                                (out / "nan.csv").string() + " --out " + (out / "x.csv").string());
  EXPECT_EQ(nan.exit_code, 1);
  EXPECT_NE(nan.output.find("nan.csv:2: field 'cog_x' is not a finite number"), std::string::npos) << nan.output;
  // --candidates needs --measures, and excludes --masks and --overlay.
  EXPECT_EQ(test::RunCli("track --candidates " + (out / "c.csv").string() + " --out " + (out / "x.csv").string()).exit_code, 2);
  EXPECT_EQ(test::RunCli("track --masks " + masks + " --candidates " + (out / "c.csv").string() + " --measures " +
                         (out / "m.csv").string() + " --out " + (out / "x.csv").string())
                .exit_code,
            2);
  fs::remove_all(out);
}

// --candidates-out writes what the tracker saw: the candidate dump `features` writes for the
// same masks, which `eval --oracle` then finds beside the track by its name.
TEST(TrackCli, CandidatesOutFeedsTheOracle) {
  const fs::path out = test::MakeTempDir("track-cli-oracle");
  ASSERT_EQ(test::RunCli("synth -q --motion wave --max-frames 12 --size 160x120 --out " + (out / "seq").string()).exit_code, 0);
  const std::string masks = (out / "seq" / "front" / "masks").string();
  const auto t = test::RunCli("track -q --masks " + masks + " --out " + (out / "t.csv").string() + " --candidates-out " +
                              (out / "t.candidates.csv").string());
  ASSERT_EQ(t.exit_code, 0) << t.output;
  ASSERT_EQ(test::RunCli("features -q --masks " + masks + " --out " + (out / "f.csv").string()).exit_code, 0);
  const auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_EQ(slurp(out / "t.candidates.csv"), slurp(out / "f.csv"));
  const auto e = test::RunCli("eval --oracle --truth " + (out / "seq" / "front").string() + " --track " + (out / "t.csv").string());
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(e.output.find("| oracle (%) | loss (%) |"), std::string::npos) << e.output;
  EXPECT_NE(e.output.find((out / "t.candidates.csv").string()), std::string::npos) << e.output;
  // From a dump, there is nothing more to write.
  EXPECT_EQ(test::RunCli("track -q --candidates " + (out / "f.csv").string() + " --measures " + (out / "m.csv").string() +
                         " --out " + (out / "x.csv").string() + " --candidates-out " + (out / "y.csv").string())
                .exit_code,
            2);
  fs::remove_all(out);
}

// The labelling options reach the labellers: with a floor above every crucial point's
// intensity no hand is tracked frame by frame (each frame detects it afresh, at the thesis's
// m_a) and none is labelled over the sequence; the head keeps its label.
TEST(TrackCli, LabellingOptionsReachTheLabellers) {
  const fs::path out = test::MakeTempDir("track-cli-label-options");
  for (const std::string options : {"", "--track-min-intensity 0.9", "--sequence", "--sequence --min-intensity 0.9"}) {
    const auto r = test::RunCli("track --masks " + SampleMasks().string() + " --out " + (out / "t.csv").string() + " -q " + options);
    ASSERT_EQ(r.exit_code, 0) << options << ": " << r.output;
    std::ifstream in(out / "t.csv");
    std::string line;
    long heads = 0, tracked_hands = 0;
    while (std::getline(in, line)) {
      heads += line.find(",head,") != std::string::npos ? 1 : 0;
      tracked_hands += line.find("_hand,") != std::string::npos && line.ends_with(",tracked") ? 1 : 0;
    }
    EXPECT_GT(heads, 40) << options;
    if (options.find("0.9") != std::string::npos) EXPECT_EQ(tracked_hands, 0) << options;
    else EXPECT_GT(tracked_hands, 60) << options;
  }
  fs::remove_all(out);
}

// Real hand-annotated masks (DAVIS 2016): no truth for the extremities, so the class-level
// check the data allows, against the mask's own box: the head label in its top 15 %, the feet
// labels in its bottom 20 %, the hands in neither band. Printed for the four clips and both
// labellers (docs/ACCURACY.md, "On real masks"); asserted frame by frame on the woman walking
// seen from the side and the tennis player lunging (the hiker's backpack takes the head, the
// dancer's mask is cut by plants: printed, not asserted).
TEST(TrackCli, DavisLabelsLieInTheirClassesBands) {
  GEOMOCAP_SKIP_WITHOUT_SHARED();
  const fs::path out = test::MakeTempDir("track-cli-davis");
  for (const std::string clip : {"lucia", "hike", "tennis", "dance-jump"}) {
    const fs::path masks = test::SharedDataDir() / "silhouettes" / "davis2016" / clip / "Annotations";
    std::vector<fs::path> files(fs::directory_iterator(masks), fs::directory_iterator{});
    std::sort(files.begin(), files.end());
    std::vector<std::pair<int, int>> rows;  // the mask's top and bottom row, per frame
    for (const fs::path& f : files) {
      const cv::Mat m = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(m.empty()) << f;
      int top = -1, bottom = -1;
      for (int y = 0; y < m.rows; ++y) {
        if (cv::countNonZero(m.row(y)) == 0) continue;
        if (top < 0) top = y;
        bottom = y;
      }
      rows.push_back({top, bottom});
    }
    for (const std::string labeller : {"", "--sequence"}) {
      const auto r = test::RunCli("track --masks " + masks.string() + " --out " + (out / "t.csv").string() + " -q " + labeller);
      ASSERT_EQ(r.exit_code, 0) << clip << ": " << r.output;
      std::ifstream in(out / "t.csv");
      std::string line;
      std::getline(in, line);
      long heads = 0, heads_in = 0, feet = 0, feet_in = 0, hands = 0, hands_in = 0;
      while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::string frame, label, x, y;
        std::getline(ss, frame, ',');
        std::getline(ss, label, ',');
        std::getline(ss, x, ',');
        std::getline(ss, y, ',');
        const auto [top, bottom] = rows.at(static_cast<size_t>(std::stoi(frame)));
        const double rel = (std::stod(y) - top) / (bottom - top + 1);
        if (label == "head") heads += 1, heads_in += rel <= 0.15 ? 1 : 0;
        if (label.ends_with("_foot")) feet += 1, feet_in += rel >= 0.8 ? 1 : 0;
        if (label.ends_with("_hand")) hands += 1, hands_in += rel > 0.15 && rel < 0.8 ? 1 : 0;
      }
      std::printf("%-10s %-14s %zu frames: head %ld / %ld in the top 15 %%, feet %ld / %ld in the bottom 20 %%, hands %ld / %ld between\n",
                  clip.c_str(), labeller.empty() ? "frame by frame" : "sequence", rows.size(), heads_in, heads, feet_in, feet, hands_in,
                  hands);
      if (!labeller.empty() || (clip != "lucia" && clip != "tennis")) continue;
      EXPECT_GT(heads, 60) << clip;
      EXPECT_GE(heads_in, heads * 95 / 100) << clip;
      EXPECT_GT(feet, 100) << clip;
      EXPECT_GE(feet_in, feet * 85 / 100) << clip;
    }
  }
  fs::remove_all(out);
}

TEST(TrackCli, BadInputsFailClearlyAndWriteNothing) {
  const fs::path dir = test::MakeTempDir("track-cli-bad");
  const fs::path text_file = dir / "text" / "frame_000.png";
  fs::create_directories(text_file.parent_path());
  std::ofstream(text_file) << "not an image";
  const fs::path bad_profile = dir / "bad.json";
  std::ofstream(bad_profile) << R"({"name": "bad"})";
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const struct {
    const char* name;
    std::string args;
    std::string expected;
  } runs[] = {
      {"non-image", "--masks " + text_file.parent_path().string(), "frame_000.png': not a readable image file"},
      {"missing masks", "--masks " + (dir / "nope").string(), "nope"},
      {"unknown profile", "--masks " + SampleMasks().string() + " --profile bipedd", "profile 'bipedd'"},
      {"bad profile", "--masks " + SampleMasks().string() + " --profile " + bad_profile.string(), "bad.json: classes: missing"},
  };
  for (const auto& run : runs) {
    const auto r = test::RunCli("track " + run.args + " --out " + (out / "t.csv").string() + " --overlay " +
                                (out / "ov.avi").string() + " -q");
    EXPECT_EQ(r.exit_code, 1) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find(run.expected), std::string::npos) << run.name << ": " << r.output;
    EXPECT_NE(r.output.find("geomocap track: error"), std::string::npos) << run.name;
    EXPECT_EQ(test::CountFiles(out), 0u) << run.name << ": partial output left behind";
  }
  EXPECT_EQ(test::RunCli("track --out /tmp/x.csv").exit_code, 2);
  EXPECT_EQ(test::RunCli("track --masks " + SampleMasks().string() + " --out /tmp/x.csv --hold -1").exit_code, 2);
  // The labelling options: out of range is a usage error naming the option, nothing written.
  for (const std::string bad : {"--track-min-intensity 1.5", "--head-first-after -1", "--min-intensity -0.1", "--max-gap 5000",
                                "--link-gate 0", "--path-cost -1", "--depth-gain -2"}) {
    const auto r = test::RunCli("track --masks " + SampleMasks().string() + " --out " + (out / "t.csv").string() + " " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find(bad.substr(0, bad.find(' '))), std::string::npos) << bad << ": " << r.output;
    EXPECT_EQ(test::CountFiles(out), 0u) << bad;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap
