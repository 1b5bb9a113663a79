// pipeline::Capture as a library call, no process spawned, on the walk tests/capture renders
// (90 frames, two views, 320x240, colour video and frames): the sink sees every frame with its
// views, masks, labels and poses; cancellation stops within a frame and leaves no clip; a side
// video that ends early is trimmed with a warning, or refused; a person entering late gives the
// frames that have one; learnt backgrounds replay their frames; a stream without a clip; the
// sink's errors and exceptions stop the capture naming the frame; bad jobs are named.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomocap/media/frame_source.h"
#include "geomocap/pipeline/capture_session.h"
#include "geomocap/rig/rig_json.h"
#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;
using pipeline::CaptureFrame;
using pipeline::CaptureJob;
using pipeline::CaptureResult;

constexpr int kFrames = 90;  // tests/capture/CMakeLists.txt renders this many

fs::path Sequence() { return CAPTURE_SEQUENCE_DIR; }

std::string FrameName(int f) {
  char name[64];
  std::snprintf(name, sizeof name, "frame_%05d.png", f);
  return name;
}

// An image sequence of `frames` frames: the empty room before `enter`, the walk's frame after.
fs::path MakeSequence(const fs::path& dir, const std::string& view, int frames, int enter) {
  fs::create_directories(dir);
  for (int f = 0; f < frames; ++f) {
    fs::copy_file(f < enter ? Sequence() / view / "background.png" : Sequence() / view / "frames" / FrameName(f), dir / FrameName(f));
  }
  return dir;
}

// A job on `front` (and `side`), with the rendered plates unless `plates` is false.
class Session {
 public:
  Session(const fs::path& front, const fs::path& side, bool plates) {
    auto rig = rig::LoadRigJson(test::SourceDir() / "rigs/vitruvian.json");
    auto map = rig::LoadBoneMapJson(test::SourceDir() / "rigs/maps/vitruvian.json");
    EXPECT_TRUE(rig.ok() && map.ok());
    rig_ = std::move(*rig);
    map_ = std::move(*map);
    job.rig = &rig_;
    job.map = &map_;
    Open(front, "front", plates, &front_, &job.front);
    if (!side.empty()) Open(side, "side", plates, &side_, &job.side);
  }

  CaptureJob job;

 private:
  static void Open(const fs::path& input, const std::string& view, bool plates, std::unique_ptr<media::FrameSource>* source,
                   pipeline::CaptureView* v) {
    auto opened = media::FrameSource::Open(input.string());
    ASSERT_TRUE(opened.ok()) << opened.status().message();
    *source = std::move(*opened);
    v->source = source->get();
    v->name = input.string();
    if (!plates) return;
    v->plate_name = (Sequence() / view / "background.png").string();
    v->plate = cv::imread(v->plate_name, cv::IMREAD_COLOR);
  }

  rig::RigDefinition rig_;
  rig::BoneMap map_;
  std::unique_ptr<media::FrameSource> front_, side_;
};

fs::path FrontVideo() { return Sequence() / "front/video.avi"; }
fs::path SideVideo() { return Sequence() / "side/video.avi"; }

// Records what it is shown and checks each frame's views are all there.
class RecordingSink : public pipeline::CaptureSink {
 public:
  explicit RecordingSink(bool two_views) : two_views_(two_views) {}

  Status OnFrame(const CaptureFrame& f) override {
    frames.push_back(f.frame);
    positions.push_back(f.position);
    poses += static_cast<long>(f.poses.size());
    for (const pipeline::PoseFrame& p : f.poses) posed_frames.push_back(p.frame);
    const bool front = f.front != nullptr && !f.front->empty() && f.front->type() == CV_8UC3 && f.front_view != nullptr &&
                       f.front_view->mask.type() == CV_8UC1 && f.front_view->mask.size() == f.front->size() && f.front_labels != nullptr;
    const bool side = two_views_ ? f.side != nullptr && f.side_view != nullptr && f.side_view->mask.size() == f.side->size() && f.side_labels != nullptr
                                 : f.side == nullptr && f.side_view == nullptr && f.side_labels == nullptr;
    complete &= front && side && f.points != nullptr && f.runner != nullptr && f.quality != nullptr && f.quality->frame == f.frame;
    return Status::Ok();
  }
  Status OnFinish(std::span<const pipeline::PoseFrame> p) override {
    finish_poses += static_cast<long>(p.size());
    return Status::Ok();
  }

  std::vector<int> frames, posed_frames;
  std::vector<long> positions;
  long poses = 0, finish_poses = 0;
  bool complete = true;

 private:
  bool two_views_;
};

std::vector<int> Range(int begin, int end) {
  std::vector<int> v;
  for (int f = begin; f < end; ++f) v.push_back(f);
  return v;
}

bool HasWarning(const CaptureResult& r, const std::string& text) {
  for (const std::string& w : r.summary.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(CaptureSession, TwoViewsShowTheSinkEveryFrameAndGiveTheWholeClip) {
  Session s(FrontVideo(), SideVideo(), true);
  RecordingSink sink(true);
  CaptureResult r;
  const Status st = pipeline::Capture(s.job, &sink, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(sink.frames, Range(0, kFrames));
  EXPECT_EQ(sink.posed_frames, Range(0, kFrames));  // one pose a frame, solved as it comes
  ASSERT_EQ(sink.positions.size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(sink.positions.back(), kFrames - 1);
  EXPECT_TRUE(sink.complete);
  EXPECT_EQ(r.clip.num_frames(), kFrames);
  EXPECT_NEAR(r.clip.frame_time_s, 1.0 / 30, 1e-9);  // the video's rate
  EXPECT_EQ(r.first_frame, 0);
  EXPECT_EQ(r.last_frame, kFrames - 1);
  EXPECT_EQ(r.side_ended_at, -1);
  EXPECT_EQ(r.summary.frames.size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(r.summary.lost_frames(), 0);
  EXPECT_TRUE(r.summary.warnings.empty()) << r.summary.warnings.front();
  EXPECT_EQ(r.summary.side_input, SideVideo().string());
  EXPECT_EQ(r.solved_clip.num_frames(), 0) << "kept only when asked";
  EXPECT_EQ(r.character.skeleton.joints.size(), r.clip.skeleton.joints.size());
  EXPECT_EQ(r.limits.size(), r.clip.skeleton.joints.size());
  EXPECT_EQ(r.clip.confidence.size(), r.clip.skeleton.joints.size() * kFrames);
}

TEST(CaptureSession, CancellationStopsBeforeTheNextFrameAndGivesNoClip) {
  {
    Session s(FrontVideo(), {}, true);
    int polls = 0;
    s.job.cancelled = [&] { return ++polls > 10; };
    RecordingSink sink(false);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, &sink, &r);
    EXPECT_EQ(st.code(), StatusCode::kCancelled) << st.message();
    EXPECT_NE(st.message().find("after 10 frames"), std::string::npos) << st.message();
    EXPECT_EQ(sink.frames, Range(0, 10));
    EXPECT_EQ(r.clip.num_frames(), 0);
  }
  {
    // While the background is learnt from the first frames: nothing is captured.
    Session s(FrontVideo(), {}, false);
    int polls = 0;
    s.job.cancelled = [&] { return ++polls > 3; };
    RecordingSink sink(false);
    CaptureResult r;
    EXPECT_EQ(pipeline::Capture(s.job, &sink, &r).code(), StatusCode::kCancelled);
    EXPECT_TRUE(sink.frames.empty());
    EXPECT_EQ(polls, 4);
  }
  {
    // After the last frame, before the clean-up.
    Session s(FrontVideo(), {}, true);
    int polls = 0;
    s.job.cancelled = [&] { return ++polls > kFrames + 1; };
    CaptureResult r;
    EXPECT_EQ(pipeline::Capture(s.job, nullptr, &r).code(), StatusCode::kCancelled);
    EXPECT_EQ(r.summary.frames.size(), static_cast<size_t>(kFrames));
    EXPECT_EQ(r.clip.num_frames(), 0);
  }
}

TEST(CaptureSession, ViewsOfDifferentLengthsAreTrimmedWithAWarningOrRefused) {
  const fs::path dir = test::MakeTempDir("capture_session_side");
  const fs::path side = MakeSequence(dir / "side", "side", 50, 0);
  {
    Session s(FrontVideo(), side, true);
    RecordingSink sink(true);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, &sink, &r);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(sink.frames, Range(0, 50));
    EXPECT_EQ(r.clip.num_frames(), 50);
    EXPECT_EQ(r.side_ended_at, 50);
    EXPECT_TRUE(HasWarning(r, "the side video '" + side.string() + "' ended at frame 50; the front video's later frames were not captured"));
  }
  {
    Session s(FrontVideo(), side, true);
    s.job.side_end = pipeline::SideVideoEnd::kError;
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, nullptr, &r);
    EXPECT_EQ(st.code(), StatusCode::kDataError);
    EXPECT_NE(st.message().find("the side video '" + side.string() + "' ended at frame 50"), std::string::npos) << st.message();
    EXPECT_EQ(r.clip.num_frames(), 0);
  }
  {
    // The other way round: the front video defines the take, and the side's extra frames are
    // said to be left out.
    const fs::path front = MakeSequence(dir / "front", "front", 50, 0);
    Session s(front, SideVideo(), true);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, nullptr, &r);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(r.clip.num_frames(), 50);
    EXPECT_EQ(r.side_ended_at, -1);
    EXPECT_TRUE(HasWarning(r, "the side video '" + SideVideo().string() + "' goes on after the front video's last frame (49)"));
  }
  fs::remove_all(dir);
}

TEST(CaptureSession, PersonEnteringLateGivesTheFramesWithThemAndSaysSo) {
  const fs::path dir = test::MakeTempDir("capture_session_late");
  const fs::path front = MakeSequence(dir / "front", "front", kFrames, 30);
  Session s(front, {}, true);
  RecordingSink sink(false);
  CaptureResult r;
  const Status st = pipeline::Capture(s.job, &sink, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(sink.frames, Range(0, kFrames));  // every frame reaches the sink, lost or not
  EXPECT_EQ(r.summary.lost_frames(), 30);
  EXPECT_TRUE(r.summary.frames[29].front_lost);
  EXPECT_FALSE(r.summary.frames[30].front_lost);
  EXPECT_EQ(r.first_frame, 30);
  EXPECT_EQ(r.last_frame, kFrames - 1);
  EXPECT_EQ(r.clip.num_frames(), kFrames - 30);
  EXPECT_TRUE(HasWarning(r, "no person in frames 0-29: the clip covers frames 30-89"));
  fs::remove_all(dir);
}

// Keeps the first frame it is shown: its index and the side view's picture.
class FirstFrames : public pipeline::CaptureSink {
 public:
  Status OnFrame(const CaptureFrame& f) override {
    if (frame < 0) {
      frame = f.frame;
      if (f.side != nullptr) f.side->copyTo(side);
    }
    return Status::Ok();
  }
  int frame = -1;
  cv::Mat side;
};

TEST(CaptureSession, BackgroundsFromTheVideoItself) {
  {
    // Learnt from the first 25 frames (the person walks through them), which are captured too.
    Session s(FrontVideo(), {}, false);
    RecordingSink sink(false);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, &sink, &r);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(sink.frames, Range(0, kFrames));
    EXPECT_EQ(r.clip.num_frames(), kFrames);
  }
  {
    // The take's first 20 frames show the empty room: the background, captured by no view.
    const fs::path dir = test::MakeTempDir("capture_session_empty");
    Session s(MakeSequence(dir / "front", "front", kFrames, 30), MakeSequence(dir / "side", "side", kFrames, 30), false);
    s.job.background.empty_frames = 20;
    RecordingSink sink(true);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, &sink, &r);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(sink.frames, Range(20, kFrames));
    EXPECT_EQ(r.first_frame, 30);
    EXPECT_EQ(r.clip.num_frames(), kFrames - 30);
    EXPECT_TRUE(HasWarning(r, "no person in frames 20-29"));
    fs::remove_all(dir);
  }
  {
    // A view with a plate skips the empty frames too: the views stay paired.
    const fs::path dir = test::MakeTempDir("capture_session_paired");
    Session s(MakeSequence(dir / "front", "front", kFrames, 30), SideVideo(), true);
    s.job.front.plate = cv::Mat();  // the front learns from its empty first frames
    s.job.background.empty_frames = 20;
    FirstFrames sink;
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, &sink, &r);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(sink.frame, 20);
    const cv::Mat side_20 = cv::imread((Sequence() / "side/frames" / FrameName(20)).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(sink.side.size(), side_20.size());
    EXPECT_EQ(cv::norm(sink.side, side_20, cv::NORM_INF), 0) << "the side frame shown with front frame 20 is not the side's frame 20";
    fs::remove_all(dir);
  }
}

TEST(CaptureSession, StreamWithoutAClipGivesEveryPoseToTheSink) {
  Session s(FrontVideo(), {}, true);
  s.job.make_clip = false;
  RecordingSink sink(false);
  CaptureResult r;
  const Status st = pipeline::Capture(s.job, &sink, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(sink.poses + sink.finish_poses, kFrames);
  EXPECT_EQ(r.clip.num_frames(), 0);
  EXPECT_EQ(r.summary.frames.size(), static_cast<size_t>(kFrames));
}

TEST(CaptureSession, KeepsTheSolvedClipBesideTheCleanedOne) {
  Session s(FrontVideo(), {}, true);
  s.job.keep_solved_clip = true;
  CaptureResult r;
  const Status st = pipeline::Capture(s.job, nullptr, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(r.solved_clip.num_frames(), kFrames);
  ASSERT_EQ(r.clip.num_frames(), kFrames);
  // The clean-up smoothed the rotations and moved the root to the ground.
  EXPECT_GT(r.summary.cleanup.jitter_before_deg, r.summary.cleanup.jitter_after_deg);
  EXPECT_NE(r.solved_clip.poses[10].root_translation.y(), r.clip.poses[10].root_translation.y());
}

// Fails or throws at frame `at`.
class FailingSink : public pipeline::CaptureSink {
 public:
  FailingSink(int at, bool do_throw) : at_(at), throw_(do_throw) {}
  Status OnFrame(const CaptureFrame& f) override {
    if (f.frame < at_) return Status::Ok();
    if (throw_) throw std::runtime_error("the sink broke");
    return IoError("overlay: disk full");
  }

 private:
  int at_;
  bool throw_;
};

TEST(CaptureSession, SinkErrorsAndExceptionsStopTheCaptureNamingTheFrame) {
  {
    Session s(FrontVideo(), {}, true);
    FailingSink sink(5, false);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, &sink, &r);
    EXPECT_EQ(st.code(), StatusCode::kIoError);
    EXPECT_EQ(st.message(), "overlay: disk full");
    EXPECT_EQ(r.summary.frames.size(), 6u);
    EXPECT_EQ(r.clip.num_frames(), 0);
  }
  {
    Session s(FrontVideo(), {}, true);
    FailingSink sink(7, true);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, &sink, &r);
    EXPECT_EQ(st.code(), StatusCode::kInternal);
    EXPECT_NE(st.message().find("frame 7: the sink broke"), std::string::npos) << st.message();
    EXPECT_NE(st.message().find(FrontVideo().string()), std::string::npos) << st.message();
    EXPECT_EQ(r.clip.num_frames(), 0);
  }
}

TEST(CaptureSession, BadJobsAreNamed) {
  const fs::path dir = test::MakeTempDir("capture_session_bad");
  {
    Session s(FrontVideo(), {}, true);
    cv::imwrite((dir / "small.png").string(), cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0)));
    s.job.front.plate_name = (dir / "small.png").string();
    s.job.front.plate = cv::imread(s.job.front.plate_name);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, nullptr, &r);
    EXPECT_EQ(st.code(), StatusCode::kDataError);
    EXPECT_NE(st.message().find("small.png': size 10x10 differs from the video's 320x240"), std::string::npos) << st.message();
  }
  {
    Session s(FrontVideo(), {}, false);
    s.job.background.empty_frames = 200;
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, nullptr, &r);
    EXPECT_EQ(st.code(), StatusCode::kDataError);
    EXPECT_NE(st.message().find("its first 200 frames were to show the empty scene, but it has only 90"), std::string::npos) << st.message();
  }
  {
    // Only the empty room: no one to capture.
    Session s(MakeSequence(dir / "empty", "front", 10, 10), {}, true);
    CaptureResult r;
    const Status st = pipeline::Capture(s.job, nullptr, &r);
    EXPECT_EQ(st.code(), StatusCode::kDataError);
    EXPECT_NE(st.message().find("no person was found in any of its 10 frames"), std::string::npos) << st.message();
    EXPECT_EQ(r.summary.frames.size(), 10u);
  }
  {
    CaptureJob job;
    CaptureResult r;
    EXPECT_EQ(pipeline::Capture(job, nullptr, &r).code(), StatusCode::kInvalidArgument);
    Session s(FrontVideo(), {}, true);
    s.job.background.learn_frames = 0;
    EXPECT_EQ(pipeline::Capture(s.job, nullptr, &r).code(), StatusCode::kInvalidArgument);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap
