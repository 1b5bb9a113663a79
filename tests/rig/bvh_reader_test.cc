#include "geomocap/rig/bvh_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "geomocap/rig/kinematics.h"
#include "rig/rig_test_util.h"

namespace geomocap::rig {
namespace {

using test::AngleBetween;
using test::DataErrorAt;
using test::kExactTolerance;
using test::LineOf;
using test::ReplaceOnce;

constexpr double kDeg = std::numbers::pi / 180;
const std::string kName = "test.bvh";

StatusOr<BvhClip> Parse(const std::string& text, const BvhReadOptions& options = {}) {
  return ParseBvh(text, kName, options);
}

// tests/data/bvh/chain3.bvh: Hips (6 channels, Z X Y) -> Knee (Z X Y) -> Ankle (X Y Z) -> End Site.
const std::string& Chain3() {
  static const std::string text = test::ReadText(test::FixturePath("chain3.bvh"));
  return text;
}

// The line errors at the end of `text` name: its last line (a final '\n' starts no new line).
int LastLine(const std::string& text) {
  const int newlines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  return text.empty() || text.back() == '\n' ? std::max(newlines, 1) : newlines + 1;
}

Eigen::Quaterniond Axis(double deg, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kDeg, axis));
}

void ExpectNear(const Eigen::Vector3d& got, const Eigen::Vector3d& want, const char* what) {
  EXPECT_LT((got - want).norm(), kExactTolerance)
      << what << ": got " << got.transpose() << ", want " << want.transpose();
}

// ---------------------------------------------------------------------------------------------
// What the reader accepts

TEST(BvhReader, Chain3StructureChannelsAndTiming) {
  const auto r = ReadBvh(test::FixturePath("chain3.bvh"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Skeleton& s = r->clip.skeleton;
  ASSERT_EQ(s.num_joints(), 3);
  EXPECT_EQ(s.joints[0].name, "Hips");
  EXPECT_EQ(s.joints[1].name, "Knee");
  EXPECT_EQ(s.joints[2].name, "Ankle");
  EXPECT_EQ(s.joints[0].parent, -1);
  EXPECT_EQ(s.joints[1].parent, 0);
  EXPECT_EQ(s.joints[2].parent, 1);
  EXPECT_EQ(s.joints[1].rest_offset, Eigen::Vector3d(0, -10, 0));
  EXPECT_EQ(s.joints[0].rotation_order, RotationOrder::kZXY);
  EXPECT_EQ(s.joints[1].rotation_order, RotationOrder::kZXY);
  EXPECT_EQ(s.joints[2].rotation_order, RotationOrder::kXYZ);
  EXPECT_FALSE(s.joints[0].end_site.has_value());
  EXPECT_FALSE(s.joints[1].end_site.has_value());
  ASSERT_TRUE(s.joints[2].end_site.has_value());
  EXPECT_EQ(*s.joints[2].end_site, Eigen::Vector3d(0, 0, 5));
  ASSERT_EQ(r->channels.size(), 3u);
  EXPECT_EQ(r->channels[0],
            (std::vector<BvhChannel>{BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition,
                                     BvhChannel::kZrotation, BvhChannel::kXrotation, BvhChannel::kYrotation}));
  EXPECT_EQ(r->channels[2],
            (std::vector<BvhChannel>{BvhChannel::kXrotation, BvhChannel::kYrotation, BvhChannel::kZrotation}));
  EXPECT_STREQ(BvhChannelName(BvhChannel::kYrotation), "Yrotation");
  EXPECT_EQ(r->clip.frame_time_s, 0.5);
  EXPECT_EQ(r->clip.num_frames(), 3);
  EXPECT_TRUE(r->warnings.empty());
  for (const Pose& p : r->clip.poses) EXPECT_TRUE(p.local_translations.empty());
  EXPECT_TRUE(r->clip.Validate().ok());
}

TEST(BvhReader, Chain3ForwardKinematicsMatchesHandComputation) {
  const auto r = Parse(Chain3());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Skeleton& s = r->clip.skeleton;
  const Eigen::Vector3d end = *s.joints[2].end_site;

  // Frame 0: rest pose. Hips (0,0,0), Knee (0,-10,0), Ankle (0,-20,0), End Site (0,-20,5).
  auto w = test::WorldTransforms(s, r->clip.poses[0]);
  ExpectNear(w[0].translation(), {0, 0, 0}, "f0 Hips");
  ExpectNear(w[1].translation(), {0, -10, 0}, "f0 Knee");
  ExpectNear(w[2].translation(), {0, -20, 0}, "f0 Ankle");
  ExpectNear(w[2] * end, {0, -20, 5}, "f0 End Site");

  // Frame 1: root at (1,2,3) turned Rz(90) (x -> y, y -> -x); Knee Rx(90) (y -> z, z -> -y).
  // Knee  = (1,2,3) + Rz90 (0,-10,0)              = (11,2,3)
  // Ankle = Knee + Rz90 Rx90 (0,-10,0) = + (0,0,-10) = (11,2,-7)
  // End   = Ankle + Rz90 Rx90 (0,0,5)  = + (5,0,0)   = (16,2,-7)
  w = test::WorldTransforms(s, r->clip.poses[1]);
  ExpectNear(w[0].translation(), {1, 2, 3}, "f1 Hips");
  ExpectNear(w[1].translation(), {11, 2, 3}, "f1 Knee");
  ExpectNear(w[2].translation(), {11, 2, -7}, "f1 Ankle");
  ExpectNear(w[2] * end, {16, 2, -7}, "f1 End Site");

  // Frame 2: Knee channels "Zrotation Xrotation Yrotation" = 90 90 0 give Rz90 * Rx90 (listing
  // order; Rx90 * Rz90 would put the Ankle at (10,-10,0)). Ankle "X Y Z" = 0 90 0: Ry90 (z -> x).
  // Ankle = (0,-10,0) + Rz90 Rx90 (0,-10,0)        = (0,-10,-10)
  // End   = Ankle + Rz90 Rx90 Ry90 (0,0,5) = + (0,5,0) = (0,-5,-10)
  w = test::WorldTransforms(s, r->clip.poses[2]);
  ExpectNear(w[1].translation(), {0, -10, 0}, "f2 Knee");
  ExpectNear(w[2].translation(), {0, -10, -10}, "f2 Ankle");
  ExpectNear(w[2] * end, {0, -5, -10}, "f2 End Site");
}

TEST(BvhReader, Chain3SamplingHalfwayBetweenFrames) {
  const auto r = Parse(Chain3());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  Pose p;
  ASSERT_TRUE(SampleClip(r->clip, 0.25, &p));  // halfway between frames 0 and 1
  ExpectNear(p.root_translation, {0.5, 1, 1.5}, "root");
  EXPECT_LT(AngleBetween(p.local_rotations[0], Axis(45, Eigen::Vector3d::UnitZ())), kExactTolerance);
  EXPECT_LT(AngleBetween(p.local_rotations[1], Axis(45, Eigen::Vector3d::UnitX())), kExactTolerance);
  // Knee = root + Rz45 (0,-10,0) = root + (10 sin 45, -10 cos 45, 0).
  const auto w = test::WorldTransforms(r->clip.skeleton, p);
  const double h = 10 * std::sqrt(0.5);
  ExpectNear(w[1].translation(), {0.5 + h, 1 - h, 1.5}, "Knee");
  // Clamped past the end: frame 2.
  ASSERT_TRUE(SampleClip(r->clip, 7.0, &p));
  EXPECT_LT(AngleBetween(p.local_rotations[2], Axis(90, Eigen::Vector3d::UnitY())), kExactTolerance);
}

TEST(BvhReader, CrlfTabsAndByteOrderMarkReadTheSame) {
  std::string crlf;
  for (const char c : Chain3()) {
    if (c == '\n')
      crlf += "\r\n";
    else if (c == ' ')
      crlf += " \t ";
    else
      crlf += c;
  }
  crlf = "\xEF\xBB\xBF" + crlf;
  const auto a = Parse(Chain3());
  const auto b = Parse(crlf);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(b->clip.skeleton.num_joints(), 3);
  ASSERT_EQ(b->clip.num_frames(), 3);
  EXPECT_EQ(b->clip.skeleton.joints[2].name, "Ankle");  // no '\r' left in names
  for (size_t f = 0; f < 3; ++f) {
    EXPECT_EQ(a->clip.poses[f].root_translation, b->clip.poses[f].root_translation);
    for (size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(a->clip.poses[f].local_rotations[j].coeffs(), b->clip.poses[f].local_rotations[j].coeffs());
    }
  }
  // Line numbers stay right with CRLF: the frame count line is still line 22.
  const auto bad = Parse(ReplaceOnce(crlf, "Frames:", "Frames"));
  EXPECT_TRUE(DataErrorAt(bad, kName, 22, "expected 'Frames:'"));
}

std::string OneJoint(const std::string& channels, const std::string& values) {
  return "HIERARCHY\nROOT R\n{\n  OFFSET 1 2 3\n  CHANNELS " + channels +
         "\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\n"
         "MOTION\nFrames: 1\nFrame Time: 0.01\n" +
         values + "\n";
}

TEST(BvhReader, AllSixRotationOrdersComposeInListingOrder) {
  const double x = 30, y = -45, z = 60;  // degrees about each axis
  const struct {
    const char* channels;
    std::string values;
    RotationOrder order;
  } cases[] = {
      {"Xrotation Yrotation Zrotation", "30 -45 60", RotationOrder::kXYZ},
      {"Xrotation Zrotation Yrotation", "30 60 -45", RotationOrder::kXZY},
      {"Yrotation Xrotation Zrotation", "-45 30 60", RotationOrder::kYXZ},
      {"Yrotation Zrotation Xrotation", "-45 60 30", RotationOrder::kYZX},
      {"Zrotation Xrotation Yrotation", "60 30 -45", RotationOrder::kZXY},
      {"Zrotation Yrotation Xrotation", "60 -45 30", RotationOrder::kZYX},
  };
  const Eigen::Quaterniond qx = Axis(x, Eigen::Vector3d::UnitX()), qy = Axis(y, Eigen::Vector3d::UnitY()),
                           qz = Axis(z, Eigen::Vector3d::UnitZ());
  const Eigen::Quaterniond expected[] = {qx * qy * qz, qx * qz * qy, qy * qx * qz,
                                         qy * qz * qx, qz * qx * qy, qz * qy * qx};
  for (size_t k = 0; k < std::size(cases); ++k) {
    SCOPED_TRACE(cases[k].channels);
    const auto r = Parse(OneJoint(std::string("3 ") + cases[k].channels, cases[k].values));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->clip.skeleton.joints[0].rotation_order, cases[k].order);
    const Eigen::Quaterniond& q = r->clip.poses[0].local_rotations[0];
    EXPECT_LT(AngleBetween(q, expected[k]), kExactTolerance);
    EXPECT_LT(AngleBetween(q, EulerToQuaternion(Eigen::Vector3d(x, y, z) * kDeg, cases[k].order)), kExactTolerance);
    // A root without position channels stays at its OFFSET.
    EXPECT_EQ(r->clip.poses[0].root_translation, Eigen::Vector3d(1, 2, 3));
  }
  // The orders really differ: XYZ and ZYX of the same angles are not the same rotation.
  EXPECT_GT(AngleBetween(expected[0], expected[5]), 0.1);
}

TEST(BvhReader, InterleavedSixChannelsMapToTheirAxes) {
  const auto r = Parse(OneJoint("6 Zrotation Xposition Yrotation Yposition Xrotation Zposition", "10 1 20 2 30 3"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->clip.skeleton.joints[0].rotation_order, RotationOrder::kZYX);
  EXPECT_EQ(r->clip.poses[0].root_translation, Eigen::Vector3d(1, 2, 3));
  const Eigen::Quaterniond want =
      Axis(10, Eigen::Vector3d::UnitZ()) * Axis(20, Eigen::Vector3d::UnitY()) * Axis(30, Eigen::Vector3d::UnitX());
  EXPECT_LT(AngleBetween(r->clip.poses[0].local_rotations[0], want), kExactTolerance);
  EXPECT_TRUE(r->clip.poses[0].local_translations.empty());  // only the root translates
}

TEST(BvhReader, SixChannelsOnEveryJointKeepPerJointTranslations) {
  const auto r = ReadBvh(test::FixturePath("six_channels.bvh"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Clip& clip = r->clip;
  ASSERT_EQ(clip.skeleton.num_joints(), 3);
  EXPECT_NEAR(clip.frame_time_s, 0.0333333, 1e-12);
  ASSERT_EQ(clip.num_frames(), 2);
  for (const Pose& p : clip.poses) {
    ASSERT_EQ(p.local_translations.size(), 3u);
    EXPECT_EQ(p.local_translations[0], p.root_translation);
  }
  // Frame 0 repeats the OFFSETs (as Bandai-Namco files do); frame 1 moves them.
  EXPECT_EQ(clip.poses[0].local_translations[1], Eigen::Vector3d(0, 90, 0));
  EXPECT_EQ(clip.poses[1].local_translations[1], Eigen::Vector3d(5, 80, 0));
  EXPECT_EQ(clip.poses[1].local_translations[2], Eigen::Vector3d(0, 12, 0));
  // Frame 1: Hips at (5,80,0) turned Ry(90) (x -> -z). Spine = Hips + Ry90 (0,12,0) = (5,92,0);
  // End Site = Spine + Ry90 (10,0,0) = (5,92,-10).
  const auto w = test::WorldTransforms(clip.skeleton, clip.poses[1]);
  ExpectNear(w[1].translation(), {5, 80, 0}, "Hips");
  ExpectNear(w[2].translation(), {5, 92, 0}, "Spine");
  ExpectNear(w[2] * *clip.skeleton.joints[2].end_site, {5, 92, -10}, "End Site");
}

TEST(BvhReader, NumberSpellingsOfRealExporters) {
  const auto r = Parse(
      OneJoint("6 Xposition Yposition Zposition Zrotation Xrotation Yrotation", ".5 -.25 +2 5.1072e-06 1E-999 -0"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->clip.poses[0].root_translation, Eigen::Vector3d(0.5, -0.25, 2));
  EXPECT_LT(AngleBetween(r->clip.poses[0].local_rotations[0], Axis(5.1072e-06, Eigen::Vector3d::UnitZ())), 1e-15);
}

TEST(BvhReader, ZeroFramesIsARestPoseFile) {
  const auto r = Parse(ReplaceOnce(OneJoint("3 Zrotation Xrotation Yrotation", ""), "Frames: 1", "Frames: 0"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->clip.num_frames(), 0);
  EXPECT_TRUE(r->warnings.empty());
}

TEST(BvhReader, ColonsInJointNamesAreKept) {
  std::string text = ReplaceOnce(Chain3(), "ROOT Hips", "ROOT mixamorig:Hips");
  const auto r = Parse(text);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->clip.skeleton.joints[0].name, "mixamorig:Hips");
  EXPECT_EQ(r->clip.skeleton.FindJoint("mixamorig:Hips"), 0);
}

TEST(BvhReader, MoreFrameLinesThanDeclaredReadsDeclaredCountAndWarns) {
  const std::string text = Chain3() + "\n5 5 5 0 0 0 0 0 0 0 0 0\n\n7 7 7 0 0 0 0 0 0 0 0 0\n";
  const auto r = Parse(ReplaceOnce(text, "Frames: 3", "Frames: 2"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->clip.num_frames(), 2);
  EXPECT_EQ(r->clip.poses[1].root_translation, Eigen::Vector3d(1, 2, 3));
  ASSERT_EQ(r->warnings.size(), 1u);
  // The first ignored line is frame 2 of the file, line 26; three non-blank lines are ignored.
  EXPECT_NE(r->warnings[0].find(kName + ":26:"), std::string::npos) << r->warnings[0];
  EXPECT_NE(r->warnings[0].find("3 frame line(s) beyond the 2 declared"), std::string::npos) << r->warnings[0];
}

TEST(BvhReader, BlankLinesBetweenFramesAreSkipped) {
  const auto r = Parse(ReplaceOnce(Chain3(), "1 2 3 90", "\n  \t\n1 2 3 90"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->clip.num_frames(), 3);
}

// ---------------------------------------------------------------------------------------------
// Error paths: each names the file, the line, and what was expected.

TEST(BvhReaderErrors, EmptyOrNotABvhFile) {
  EXPECT_TRUE(DataErrorAt(Parse(""), kName, 1, "expected 'HIERARCHY' at the start of a BVH file, found end of file"));
  EXPECT_TRUE(
      DataErrorAt(Parse("\n\nfoo bar"), kName, 3, "expected 'HIERARCHY' at the start of a BVH file, found 'foo'"));
  EXPECT_TRUE(
      DataErrorAt(Parse("HIERARCHY\nJOINT Hips"), kName, 2, "expected 'ROOT' after 'HIERARCHY', found 'JOINT'"));
  EXPECT_TRUE(
      DataErrorAt(Parse("HIERARCHY\nROOT\n"), kName, 2, "expected a joint name after 'ROOT', found end of file"));
  EXPECT_TRUE(DataErrorAt(Parse("HIERARCHY\nROOT Hips\nOFFSET"), kName, 3,
                          "expected '{' after joint name 'Hips', found 'OFFSET'"));
}

TEST(BvhReaderErrors, TruncatedInsideTheHierarchy) {
  const std::string& t = Chain3();
  const std::string cut = t.substr(0, t.find("JOINT Ankle"));  // ends after the Knee's CHANNELS line
  EXPECT_TRUE(DataErrorAt(Parse(cut), kName, LastLine(cut),
                          "unexpected end of file inside joint 'Knee' (opened at line 6): expected '}'"));
  const std::string cut2 = t.substr(0, t.find("{", t.find("End Site")));
  EXPECT_TRUE(DataErrorAt(Parse(cut2), kName, LastLine(cut2),
                          "expected '{' in the End Site of joint 'Ankle', found end of file"));
  const std::string cut3 = t.substr(0, t.find("-10.0 0.0\n\t\tCHANNELS 3"));  // inside the Knee OFFSET
  EXPECT_TRUE(DataErrorAt(Parse(cut3), kName, LastLine(cut3),
                          "expected 3 numbers for the OFFSET of joint 'Knee', found end of file as number 2"));
}

TEST(BvhReaderErrors, TruncatedInsideTheMotionSection) {
  const std::string& t = Chain3();
  const std::string no_motion = t.substr(0, t.find("MOTION"));
  EXPECT_TRUE(DataErrorAt(Parse(no_motion), kName, LastLine(no_motion),
                          "expected 'MOTION' after the HIERARCHY, found end of file"));
  const std::string no_time = t.substr(0, t.find("Frame Time"));
  EXPECT_TRUE(DataErrorAt(Parse(no_time), kName, LastLine(no_time), "expected 'Frame' after the frame count"));
  // The last frame line cut after its 7th value.
  const std::string cut_line = t.substr(0, t.find("0 0 0 0 0 0 90 90 0 0 90 0") + 13);
  EXPECT_TRUE(DataErrorAt(Parse(cut_line), kName, 26, "frame 2 has 7 values, expected 12 (the channels declared"));
}

TEST(BvhReaderErrors, MissingOrMisspelledMotion) {
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "MOTION", "MOTON")), kName, 21,
                          "expected 'MOTION' after the HIERARCHY, found 'MOTON'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Frames:", "Frame:")), kName, 22,
                          "expected 'Frames:' after 'MOTION', found 'Frame:'"));
}

TEST(BvhReaderErrors, WrongChannelCount) {
  const int line = LineOf(Chain3(), "CHANNELS 3 Zrotation");
  ASSERT_EQ(line, 9);
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Zrotation Xrotation Yrotation",
                                            "CHANNELS 4 Zrotation Xrotation Yrotation Xposition")),
                          kName, line, "expected 3 or 6 channels for joint 'Knee', found '4'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 0")), kName,
                          line, "expected 3 or 6 channels for joint 'Knee', found '0'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Zrotation", "CHANNELS three Zrotation")), kName, line,
                          "expected 3 or 6 channels for joint 'Knee', found 'three'"));
}

TEST(BvhReaderErrors, UnknownRepeatedOrMisplacedChannelNames) {
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Zrotation Xrotation Yrotation\n\t\tJOINT",
                                            "Zrotation Wrotation Yrotation\n\t\tJOINT")),
                          kName, 9,
                          "expected a channel name (Xposition, Yposition, Zposition, Xrotation, Yrotation or "
                          "Zrotation) for joint 'Knee', found 'Wrotation'"));
  // Case matters: every exporter writes "Xrotation".
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Xrotation", "CHANNELS 3 xrotation")), kName, 13,
                          "found 'xrotation'"));
  EXPECT_TRUE(
      DataErrorAt(Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Xrotation Yrotation", "CHANNELS 3 Xrotation Xrotation")),
                  kName, 13, "channel 'Xrotation' listed twice for joint 'Ankle'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Xrotation Yrotation Zrotation",
                                            "CHANNELS 3 Xposition Yposition Zposition")),
                          kName, 13,
                          "expected only rotation channels in CHANNELS 3 of joint 'Ankle', found 'Xposition'"));
}

TEST(BvhReaderErrors, NonNumbers) {
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "OFFSET 0.0 -10.0 0.0", "OFFSET 0.0 -1O.0 0.0")), kName, 8,
                          "expected 3 numbers for the OFFSET of joint 'Knee', found '-1O.0' as number 2"));
  // Value 8 of a line: Hips has 6 channels, then Knee's Zrotation (7) and Xrotation (8).
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "1 2 3 90 0 0 0 90 0", "1 2 3 90 0 0 0 abc 0")), kName, 25,
                          "expected a number for Xrotation of joint 'Knee' (value 8 of frame 1), found 'abc'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "1 2 3 90", "1 2,5 3 90")), kName, 25,
                          "expected a number for Yposition of joint 'Hips' (value 2 of frame 1), found '2,5'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Frames: 3", "Frames: 3.5")), kName, 22,
                          "expected a non-negative integer frame count after 'Frames:', found '3.5'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Frames: 3", "Frames: -3")), kName, 22,
                          "expected a non-negative integer frame count"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Frame Time: 0.5", "Frame Time: fast")), kName, 23,
                          "expected a positive number of seconds after 'Frame Time:', found 'fast'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Frame Time: 0.5", "Frame Time: 0")), kName, 23,
                          "expected a positive number of seconds"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Frame Time: 0.5", "Frame Time: 0.5 s")), kName, 23,
                          "expected the end of the line after the frame time, found 's'"));
}

TEST(BvhReaderErrors, NonFiniteValues) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999", "NAN"}) {
    SCOPED_TRACE(bad);
    EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "1 2 3 90", std::string("1 ") + bad + " 3 90")), kName, 25,
                            "for Yposition of joint 'Hips' (value 2 of frame 1) is not finite"));
  }
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "OFFSET 0.0 0.0 5.0", "OFFSET 0.0 nan 5.0")), kName, 16,
                          "the End Site OFFSET of joint 'Ankle' has a non-finite value 'nan'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Frame Time: 0.5", "Frame Time: inf")), kName, 23,
                          "expected a positive number of seconds"));
}

TEST(BvhReaderErrors, WrongNumberOfValuesOnAFrameLine) {
  const std::string line1 = "1 2 3 90 0 0 0 90 0 0 0 0";
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), line1, line1 + " 7 8")), kName, 25,
                          "frame 1 has 14 values, expected 12 (the channels declared in the HIERARCHY)"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), line1, "1 2 3 90 0 0 0 90 0 0 0")), kName, 25,
                          "frame 1 has 11 values, expected 12 (the channels declared in the HIERARCHY)"));
}

TEST(BvhReaderErrors, FewerFrameLinesThanDeclared) {
  const std::string text = ReplaceOnce(Chain3(), "Frames: 3", "Frames: 5");
  EXPECT_TRUE(DataErrorAt(Parse(text), kName, LastLine(text),
                          "the file ends after 3 frame lines, but 'Frames:' (line 22) declares 5"));
  // A huge declared count neither allocates for it nor crashes.
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "Frames: 3", "Frames: 9000000000000000000")), kName,
                          LastLine(text), "declares 9000000000000000000"));
}

TEST(BvhReaderErrors, StructuralMistakes) {
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "JOINT Ankle", "JOINT Knee")), kName, 10,
                          "duplicate joint name 'Knee', already used at line 6"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "\t\tOFFSET 0.0 -10.0 0.0\n\t\tCHANNELS 3 Zrotation",
                                            "\t\tOFSET 0.0 -10.0 0.0\n\t\tCHANNELS 3 Zrotation")),
                          kName, 8,
                          "expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint 'Knee', found 'OFSET'"));
  EXPECT_TRUE(DataErrorAt(
      Parse(ReplaceOnce(Chain3(), "\t\tOFFSET 0.0 -10.0 0.0\n\t\tCHANNELS 3 Zrotation", "\t\tCHANNELS 3 Zrotation")),
      kName, 18, "joint 'Knee' (line 6) has no OFFSET"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Xrotation Yrotation Zrotation", "")), kName, 18,
                          "joint 'Ankle' (line 10) has no CHANNELS"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Xrotation Yrotation Zrotation",
                                            "CHANNELS 3 Xrotation Yrotation Zrotation OFFSET 1 1 1")),
                          kName, 13, "second OFFSET for joint 'Ankle'"));
  EXPECT_TRUE(DataErrorAt(
      Parse(ReplaceOnce(Chain3(), "CHANNELS 3 Xrotation Yrotation Zrotation",
                        "CHANNELS 3 Xrotation Yrotation Zrotation CHANNELS 3 Xrotation Yrotation Zrotation")),
      kName, 13, "second CHANNELS line for joint 'Ankle'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "End Site", "End Site { OFFSET 0 0 1 } End Site")), kName, 14,
                          "second End Site for joint 'Ankle'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "End Site", "End Sight")), kName, 14,
                          "expected 'Site' after 'End' (End Site) in joint 'Ankle', found 'Sight'"));
  EXPECT_TRUE(DataErrorAt(Parse(ReplaceOnce(Chain3(), "OFFSET 0.0 0.0 5.0", "OFFSET 0.0 0.0 5.0 CHANNELS")), kName, 16,
                          "expected '}' closing the End Site of joint 'Ankle', found 'CHANNELS'"));
}

TEST(BvhReaderErrors, SecondRootIsUnsupportedWithItsLine) {
  const std::string& t = Chain3();
  const size_t motion = t.find("MOTION");
  const std::string two_roots = t.substr(0, motion) + "ROOT Other\n{\n}\n" + t.substr(motion);
  const auto r = Parse(two_roots);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(r.status().message().find(kName + ":21: a second ROOT"), std::string::npos) << r.status().message();
}

// A chain of `depth` joints, each 1 unit above its parent, one frame of zeros.
std::string Deep(int depth) {
  std::string text = "HIERARCHY\n";
  for (int d = 0; d < depth; ++d) {
    text += (d == 0 ? "ROOT J0\n" : "JOINT J" + std::to_string(d) + "\n");
    text += "{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  }
  for (int d = 0; d < depth; ++d) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 0.1\n";
  for (int d = 0; d < depth; ++d) text += "0 0 0 ";
  return text + "\n";
}

TEST(BvhReaderErrors, HierarchyDeeperThanTheLimit) {
  const auto ok = Parse(Deep(256));
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  const auto w = test::WorldTransforms(ok->clip.skeleton, ok->clip.poses[0]);
  ExpectNear(w.back().translation(), {0, 256, 0}, "J255");  // the root's OFFSET counts too

  const std::string deep = Deep(300);
  EXPECT_TRUE(DataErrorAt(Parse(deep), kName, LineOf(deep, "JOINT J256"),
                          "joint 'J256' is nested deeper than 256 levels (BvhReadOptions::max_depth)"));
  BvhReadOptions shallow;
  shallow.max_depth = 2;
  EXPECT_TRUE(DataErrorAt(Parse(Chain3(), shallow), kName, 10, "joint 'Ankle' is nested deeper than 2 levels"));
}

TEST(BvhReaderErrors, TooManyJoints) {
  // 1100 siblings under one root: shallow, but more joints than the default limit of 1024.
  std::string text = "HIERARCHY\nROOT Root\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int k = 1; k < 1100; ++k) {
    text += "JOINT J" + std::to_string(k) + "\n{\nOFFSET 1 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n";
  }
  text += "}\nMOTION\nFrames: 0\nFrame Time: 0.1\n";
  EXPECT_TRUE(DataErrorAt(Parse(text), kName, LineOf(text, "JOINT J1024\n"),
                          "more than 1024 joints (BvhReadOptions::max_joints)"));
  BvhReadOptions few;
  few.max_joints = 2;
  EXPECT_TRUE(DataErrorAt(Parse(Chain3(), few), kName, 10, "more than 2 joints"));
}

TEST(BvhReaderErrors, BadOptionsAndMissingFile) {
  BvhReadOptions bad;
  bad.max_depth = 0;
  EXPECT_EQ(Parse(Chain3(), bad).status().code(), StatusCode::kInvalidArgument);
  const auto r = ReadBvh(test::FixturePath("no_such_file.bvh"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("no_such_file.bvh"), std::string::npos);
}

// Never crash, never throw: every prefix of a valid file, and random corruptions of it, give
// either a clip that validates or a data error.
TEST(BvhReaderRobustness, EveryTruncationAndRandomCorruption) {
  const std::string& t = Chain3();
  auto check = [](const std::string& text) {
    const auto r = Parse(text);
    if (r.ok()) {
      EXPECT_TRUE(r->clip.Validate().ok()) << r->clip.Validate().ToString();
    } else {
      EXPECT_TRUE(r.status().code() == StatusCode::kDataError || r.status().code() == StatusCode::kUnsupported)
          << r.status().ToString();
      EXPECT_NE(r.status().message().find(kName + ":"), std::string::npos) << r.status().message();
    }
    return r.ok();
  };
  int accepted = 0;
  for (size_t n = 0; n <= t.size(); ++n) accepted += check(t.substr(0, n)) ? 1 : 0;
  // Only cuts inside the trailing newline of the last frame line (or right after it) are complete.
  EXPECT_EQ(accepted, 2);

  std::mt19937 rng(7);
  const std::string alphabet = " \t\r\n{}0123456789.-+eEXYZnaif#:";
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = t;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) text[rng() % text.size()] = alphabet[rng() % alphabet.size()];
    check(text);
  }
}

}  // namespace
}  // namespace geomocap::rig
