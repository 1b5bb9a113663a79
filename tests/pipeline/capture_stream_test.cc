// The capture's long-input path gives the same bytes and the same clip as the whole-in-memory
// one: StreamBvh and StreamGlb against FormatBvh and FormatGltf(kGlb), StreamCaptureReportJson
// against FormatCaptureReportJson, CaptureClipBuilder against MakeCaptureClip (gaps, trimming,
// residual scaling). scripts/long_input.sh measures what they save on an hour of video.
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../exporters/test_clips.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/pipeline/capture.h"

namespace geomocap::pipeline {
namespace {

// Collects a streaming writer's pieces.
struct Collected {
  std::string bytes;
  int pieces = 0;
  exporters::ByteSink sink() {
    return [this](std::string_view b) {
      bytes.append(b);
      ++pieces;
    };
  }
};

// A clip of the vitruvian rig with a confidence table of tracker levels scaled by residuals
// (any value in [0, 1], not only three decimals).
rig::Clip ClipWithConfidence(int frames) {
  rig::Clip clip = exporters::test_clips::Motion(exporters::test_clips::Vitruvian(), frames, 7);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  clip.confidence.resize(static_cast<size_t>(frames) * clip.skeleton.joints.size());
  for (float& c : clip.confidence) c = u(rng) < 0.3f ? 1.0f : u(rng);
  return clip;
}

TEST(CaptureStream, BvhStreamedInPiecesIsFormatBvh) {
  const rig::Clip clip = exporters::test_clips::Motion(exporters::test_clips::Vitruvian(), 3000, 1);
  const rig::BoneMap map = exporters::test_clips::VitruvianMap();
  exporters::BvhExportOptions options;
  options.map = &map;
  options.tpose_first_frame = true;
  auto whole = exporters::FormatBvh(clip, options);
  ASSERT_TRUE(whole.ok()) << whole.status().message();
  Collected streamed;
  ASSERT_TRUE(exporters::StreamBvh(clip, options, streamed.sink()).ok());
  EXPECT_GT(streamed.pieces, 2);  // never one string
  EXPECT_EQ(streamed.bytes, *whole);
}

TEST(CaptureStream, BvhErrorsBeforeAnyByte) {
  rig::Clip clip = exporters::test_clips::Motion(exporters::test_clips::Vitruvian(), 10, 1);
  clip.poses[4].root_translation.x() = std::nan("");
  Collected streamed;
  EXPECT_FALSE(exporters::StreamBvh(clip, {}, streamed.sink()).ok());
  EXPECT_EQ(streamed.pieces, 0);
}

TEST(CaptureStream, GlbStreamedIsFormatGltfByteForByte) {
  const rig::BoneMap map = exporters::test_clips::VitruvianMap();
  for (const int frames : {1, 5, 2500}) {
    for (const bool confidence : {true, false}) {
      for (const bool body : {true, false}) {
        for (const double tolerance : {0.0, 1.0}) {
          rig::Clip clip = ClipWithConfidence(frames);
          if (!confidence) clip.confidence.clear();
          exporters::GltfExportOptions options;
          options.map = &map;
          options.body_mesh = body;
          options.rotation_tolerance_deg = tolerance;
          auto whole = exporters::FormatGltf(clip, options, exporters::GltfContainer::kGlb);
          ASSERT_TRUE(whole.ok()) << whole.status().message();
          Collected streamed;
          exporters::GltfFile stats;
          ASSERT_TRUE(exporters::StreamGlb(clip, options, streamed.sink(), &stats).ok());
          SCOPED_TRACE(testing::Message() << frames << " frames, confidence " << confidence << ", body " << body << ", tolerance " << tolerance);
          ASSERT_EQ(streamed.bytes.size(), whole->main.size());
          EXPECT_TRUE(streamed.bytes == whole->main);
          EXPECT_EQ(stats.keys, whole->keys);
          EXPECT_EQ(stats.keys_every_frame, whole->keys_every_frame);
        }
      }
    }
  }
}

TEST(CaptureStream, GlbErrorsBeforeAnyByte) {
  rig::Clip clip = ClipWithConfidence(10);
  clip.confidence[3] = 2.0f;  // outside [0, 1]
  Collected streamed;
  EXPECT_FALSE(exporters::StreamGlb(clip, {}, streamed.sink()).ok());
  EXPECT_EQ(streamed.pieces, 0);
}

CaptureSummary Summary(int frames, bool side) {
  CaptureSummary s;
  s.input = "front \"take\".mp4";
  if (side) s.side_input = "side.mp4";
  s.fps = 25;
  s.cleanup.ground_shift_m = -0.0123;
  s.cleanup.contacts = 7;
  s.cleanup.jitter_before_deg = 1.5;
  s.warnings = {"the side video ended early", "a warning with a\nnewline"};
  std::mt19937 rng(5);
  for (int f = 0; f < frames; ++f) {
    CaptureFrameQuality q;
    q.frame = 10 + f;
    q.front_lost = rng() % 7 == 0;
    q.side_lost = side && rng() % 9 == 0;
    q.merged = rng() % 5 == 0;
    q.cut_by_border = rng() % 11 == 0;
    for (auto& o : q.origin) o = static_cast<PointOrigin>(rng() % 4);
    q.residual_m = 0.001 * static_cast<double>(rng() % 200);
    s.frames.push_back(q);
  }
  return s;
}

TEST(CaptureStream, ReportStreamedIsFormatCaptureReportJson) {
  for (const int frames : {0, 1, 3, 4000}) {
    for (const bool side : {false, true}) {
      const CaptureSummary s = Summary(frames, side);
      Collected streamed;
      StreamCaptureReportJson(s, streamed.sink());
      EXPECT_EQ(streamed.bytes, FormatCaptureReportJson(s)) << frames << " frames";
      if (frames == 4000) {
        EXPECT_GT(streamed.pieces, 2);
      }
    }
  }
}

// Poses with gaps in their frame numbers, residuals and confidences, as Pose3dRunner gives.
std::vector<PoseFrame> Poses(const rig::Skeleton& skeleton) {
  const rig::Clip motion = exporters::test_clips::Motion(exporters::test_clips::Vitruvian(), 60, 2);
  std::vector<PoseFrame> poses;
  std::mt19937 rng(9);
  int frame = 5;
  for (int k = 0; k < 40; ++k) {
    PoseFrame p;
    p.frame = frame;
    frame += k % 9 == 4 ? 3 : 1;  // a few gaps
    p.pose = motion.poses[static_cast<size_t>(k)];
    p.residual_m = 0.001 * static_cast<double>(rng() % 120);
    p.confidence.clear();
    for (size_t j = 0; j < skeleton.joints.size(); ++j) p.confidence.push_back(static_cast<float>(rng() % 5) / 4.0f);
    poses.push_back(p);
  }
  return poses;
}

void ExpectSameClip(const rig::Clip& want, const rig::Clip& got) {
  ASSERT_EQ(got.num_frames(), want.num_frames());
  EXPECT_EQ(got.frame_time_s, want.frame_time_s);
  EXPECT_EQ(got.skeleton.joints.size(), want.skeleton.joints.size());
  EXPECT_EQ(got.confidence, want.confidence);  // exactly: the same float operations
  for (size_t f = 0; f < want.poses.size(); ++f) {
    EXPECT_EQ(got.poses[f].root_translation, want.poses[f].root_translation) << f;
    ASSERT_EQ(got.poses[f].local_rotations.size(), want.poses[f].local_rotations.size());
    for (size_t j = 0; j < want.poses[f].local_rotations.size(); ++j) {
      EXPECT_EQ(got.poses[f].local_rotations[j].coeffs(), want.poses[f].local_rotations[j].coeffs()) << f << " " << j;
    }
  }
}

class ClipBuilder : public testing::Test {
 protected:
  void SetUp() override {
    auto created = Pose3dRunner::Create(exporters::test_clips::Vitruvian(), exporters::test_clips::VitruvianMap(), Pose3dOptions{});
    ASSERT_TRUE(created.ok()) << created.status().message();
    poser_.emplace(std::move(*created));
  }
  std::optional<Pose3dRunner> poser_;
};

TEST_F(ClipBuilder, CaptureClipBuilderIsMakeCaptureClip) {
  const std::vector<PoseFrame> poses = Poses(poser_->skeleton());
  CaptureClipBuilder builder(poser_->skeleton(), 0.04, 0.05);
  for (const PoseFrame& p : poses) builder.Append(p);
  ExpectSameClip(MakeCaptureClip(*poser_, poses, 0.04, 0.05), builder.Release());
}

TEST_F(ClipBuilder, KeepFramesIsErasingThePosesOutside) {
  const std::vector<PoseFrame> poses = Poses(poser_->skeleton());
  // Ranges that start and end inside a gap, on a pose, before and after every pose.
  for (const auto& [begin, end] : std::vector<std::pair<int, int>>{{0, 1000}, {8, 30}, {10, 24}, {12, 40}, {46, 46}, {1000, 2000}, {0, 4}}) {
    std::vector<PoseFrame> kept = poses;
    std::erase_if(kept, [&](const PoseFrame& p) { return p.frame < begin || p.frame > end; });
    CaptureClipBuilder builder(poser_->skeleton(), 0.04, 0.05);
    for (const PoseFrame& p : poses) builder.Append(p);
    builder.KeepFrames(begin, end);
    SCOPED_TRACE(testing::Message() << "frames " << begin << "-" << end);
    ExpectSameClip(MakeCaptureClip(*poser_, kept, 0.04, 0.05), builder.Release());
  }
}

TEST_F(ClipBuilder, OnePoseWithoutConfidenceDropsTheTable) {
  std::vector<PoseFrame> poses = Poses(poser_->skeleton());
  poses[17].confidence.clear();
  CaptureClipBuilder builder(poser_->skeleton(), 0.04, 0.05);
  for (const PoseFrame& p : poses) builder.Append(p);
  const rig::Clip clip = builder.Release();
  EXPECT_TRUE(clip.confidence.empty());
  ExpectSameClip(MakeCaptureClip(*poser_, poses, 0.04, 0.05), clip);
}

}  // namespace
}  // namespace geomocap::pipeline
