// The live module without a network: the paced source (a video file's frames released at its
// rate; stale frames skipped when the consumer falls behind, the follower view kept paired;
// stop() ends the input) and the stream's messages (the layout docs/LIVE.md gives).
#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "geomocap/live/paced_source.h"
#include "geomocap/live/pose_message.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::live {
namespace {

using namespace std::chrono_literals;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// `n` frames of 64x48 whose first pixel holds the frame index.
class MemorySource : public media::FrameSource {
 public:
  MemorySource(int n, double fps) : n_(n) {
    info_.kind = "video";
    info_.fps = fps;
    info_.frame_count = n;
    info_.size = cv::Size(64, 48);
  }
  StatusOr<bool> Next(cv::Mat* bgr, int* index) override {
    if (next_ >= n_) return false;
    bgr->create(48, 64, CV_8UC3);
    bgr->setTo(cv::Scalar::all(0));
    bgr->at<cv::Vec3b>(0, 0)[0] = static_cast<uchar>(next_);
    *index = next_++;
    return true;
  }

 private:
  int n_, next_ = 0;
};

TEST(PacedSource, ReleasesFramesAtTheVideoRate) {
  MemorySource inner(10, 100);
  PacedSource paced(&inner, {});
  cv::Mat f;
  int index = -1;
  const auto start = Clock::now();
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(*paced.Next(&f, &index));
    EXPECT_EQ(index, k);
  }
  const double ms = Ms(Clock::now() - start);
  EXPECT_GE(ms, 89.0);  // frame 9 is due 90 ms after frame 0
  EXPECT_LT(ms, 400.0);
  EXPECT_FALSE(*paced.Next(&f, &index));
  EXPECT_EQ(paced.dropped(), 0);
  ASSERT_TRUE(paced.Arrival(9).has_value());
  ASSERT_TRUE(paced.Arrival(0).has_value());
  EXPECT_NEAR(Ms(*paced.Arrival(9) - *paced.Arrival(0)), 90.0, 0.01);
}

TEST(PacedSource, SkipsStaleFramesWhenTheConsumerFallsBehindAndKeepsTheViewsPaired) {
  MemorySource inner(30, 100), side(30, 100);
  PacedSource paced(&inner, {}, &side);
  cv::Mat f, g;
  int index = -1, side_index = -1;
  long got = 0;
  while (*paced.Next(&f, &index)) {
    ASSERT_TRUE(*side.Next(&g, &side_index));
    EXPECT_EQ(side_index, index) << "the side view's frame is the front's";
    EXPECT_EQ(f.at<cv::Vec3b>(0, 0)[0], index);
    ++got;
    std::this_thread::sleep_for(25ms);  // 2.5 frame periods of work a frame
  }
  EXPECT_GT(paced.dropped(), 10);
  EXPECT_EQ(got + paced.dropped(), 30);
  EXPECT_EQ(paced.returned(), got);
}

// A video that decodes slower than its rate (25 ms a frame at 100 fps) still gives a frame per
// call: staleness is judged when the frame is asked for, not once it is decoded.
class SlowSource : public MemorySource {
 public:
  using MemorySource::MemorySource;
  StatusOr<bool> Next(cv::Mat* bgr, int* index) override {
    std::this_thread::sleep_for(25ms);
    return MemorySource::Next(bgr, index);
  }
};

TEST(PacedSource, ADecoderSlowerThanTheRateStillYieldsFrames) {
  SlowSource inner(24, 100);
  PacedSource paced(&inner, {});
  cv::Mat f;
  int index = -1, last = -1;
  while (*paced.Next(&f, &index)) {
    EXPECT_GT(index, last);
    last = index;
  }
  EXPECT_GE(paced.returned(), 4);  // judged after decoding, only the first frame would be returned
  EXPECT_EQ(paced.returned() + paced.dropped(), 24);
}

TEST(PacedSource, StopEndsTheInputLikeItsEnd) {
  MemorySource inner(1000, 10);
  std::atomic<bool> stop{false};
  PacedSourceOptions o;
  o.stop = [&] { return stop.load(); };
  PacedSource paced(&inner, o);
  cv::Mat f;
  int index = -1;
  ASSERT_TRUE(*paced.Next(&f, &index));
  std::thread stopper([&] {
    std::this_thread::sleep_for(30ms);
    stop = true;
  });
  const auto start = Clock::now();
  EXPECT_FALSE(*paced.Next(&f, &index));  // frame 1 was due in 100 ms: the stop comes first
  EXPECT_LT(Ms(Clock::now() - start), 95.0);
  EXPECT_TRUE(paced.stopped());
  stopper.join();
}

rig::Skeleton TwoBones() {
  rig::Skeleton s;
  s.joints.resize(2);
  s.joints[0].name = "hips";
  s.joints[0].rest_offset = Eigen::Vector3d(0, 1, 0);
  s.joints[1].name = "spine";
  s.joints[1].parent = 0;
  s.joints[1].rest_offset = Eigen::Vector3d(0, 0.2, 0);
  return s;
}

TEST(PoseMessage, TheLayoutDocsLiveGives) {
  const rig::Skeleton s = TwoBones();
  const std::vector<std::string> names = {"Hips", "Spine"};
  StreamInfo info;
  info.source = "take.mp4";
  info.fps = 30;
  info.image_size = cv::Size(320, 240);
  info.avatar_url = "/avatar.glb";
  const nlohmann::json sk = nlohmann::json::parse(FormatSkeletonMessage(s, names, info));
  EXPECT_EQ(sk["version"], kProtocolVersion);
  EXPECT_EQ(sk["type"], "skeleton");
  EXPECT_EQ(sk["bones"].size(), 2u);
  EXPECT_EQ(sk["bones"][1]["name"], "Spine");
  EXPECT_EQ(sk["bones"][1]["parent"], 0);
  EXPECT_DOUBLE_EQ(sk["bones"][1]["offset"][1].get<double>(), 0.2);
  EXPECT_EQ(sk["image"][0], 320);

  rig::Pose pose = rig::RestPose(s);
  pose.root_translation = Eigen::Vector3d(0.1, 0.9, -0.3);
  pose.local_rotations[1] = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  std::vector<Eigen::Isometry3d> world(2);
  ASSERT_TRUE(rig::ComputeWorldTransforms(s, pose, world));
  label::TrackedFrame labels;
  labels.labels[0].state = label::LabelState::kTracked;
  labels.labels[0].position = {160.5f, 20.25f};
  const std::vector<cv::Point> outline = {{1, 2}, {3, 4}, {5, 6}};
  PoseSample sample;
  sample.frame = 12;
  sample.seq = 3;
  sample.time_s = 0.4;
  sample.person = true;
  sample.pose = &pose;
  sample.world = world;
  sample.labels = &labels;
  sample.outline = &outline;
  sample.latency_ms = 4.25;
  std::string text = "old";
  FormatPoseMessage(sample, names, &text);
  const nlohmann::json m = nlohmann::json::parse(text);
  EXPECT_EQ(m["version"], kProtocolVersion);
  EXPECT_EQ(m["type"], "pose");
  EXPECT_EQ(m["frame"], 12);
  EXPECT_EQ(m["seq"], 3);
  EXPECT_DOUBLE_EQ(m["latency_ms"].get<double>(), 4.25);
  EXPECT_DOUBLE_EQ(m["root"][2].get<double>(), -0.3);
  ASSERT_EQ(m["rotations"].size(), 2u);
  EXPECT_NEAR(m["rotations"][1][0].get<double>(), std::sin(0.25), 1e-9);  // x, y, z, w
  EXPECT_NEAR(m["rotations"][1][3].get<double>(), std::cos(0.25), 1e-9);
  ASSERT_EQ(m["positions"].size(), 2u);
  for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(m["positions"][1][k].get<double>(), world[1].translation()[static_cast<Eigen::Index>(k)], 1e-6);
  EXPECT_EQ(m["labels"]["head"]["state"], "tracked");
  EXPECT_DOUBLE_EQ(m["labels"]["head"]["x"].get<double>(), 160.5);
  EXPECT_FALSE(m["labels"].contains("left_hand"));
  EXPECT_EQ(m["outline"], nlohmann::json({1, 2, 3, 4, 5, 6}));

  sample.pose = nullptr;  // no pose: no rotations
  FormatPoseMessage(sample, names, &text);
  EXPECT_FALSE(nlohmann::json::parse(text).contains("rotations"));
}

TEST(PoseMessage, SilhouetteOutlineIsTheLargestContourSimplified) {
  cv::Mat mask(120, 160, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(40, 10, 30, 100), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(120, 10, 5, 5), cv::Scalar(255), cv::FILLED);  // a speck
  std::vector<cv::Point> outline;
  SilhouetteOutline(mask, 1.5, 160, &outline);
  ASSERT_EQ(outline.size(), 4u);
  for (const cv::Point& p : outline) EXPECT_TRUE(p.x >= 40 && p.x <= 69 && p.y >= 10 && p.y <= 109);
  SilhouetteOutline(cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)), 1.5, 160, &outline);
  EXPECT_TRUE(outline.empty());
}

TEST(PoseMessage, UnityBoneNamesForTheJointsThatStartBones) {
  EXPECT_STREQ(UnityHumanBoneName(rig::BoneRole::kHips), "Hips");
  EXPECT_STREQ(UnityHumanBoneName(rig::BoneRole::kLeftShoulder), "LeftUpperArm");
  EXPECT_STREQ(UnityHumanBoneName(rig::BoneRole::kRightKnee), "RightLowerLeg");
  EXPECT_EQ(UnityHumanBoneName(rig::BoneRole::kHeadTop), nullptr);
  EXPECT_EQ(UnityHumanBoneName(rig::BoneRole::kLeftHandTip), nullptr);
}

}  // namespace
}  // namespace geomocap::live
