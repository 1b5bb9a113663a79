// The Bayesian tracker end to end (thesis Chapter 3): rendered clean sequences scored with the
// thesis's metric, thresholds at the measured figures (docs/ACCURACY.md) plus a few frames'
// margin, so that a regression of the tracker, the maps or the profiles fails here.
#include <cstdio>

#include <gtest/gtest.h>

#include "geomocap/evaluation/track_eval.h"
#include "geomocap/pipeline/track_labeller.h"
#include "geomocap/synth/sequence.h"
#include "support/test_paths.h"

namespace geomocap::pipeline {
namespace {

TEST(TrackAccuracy, CleanFrontalSequencesWithTheirProfiles) {
  const auto dir = test::MakeTempDir("track_accuracy");
  struct Case {
    const char* motion;
    const char* profile;
    double max_average;  // label level, %
  };
  for (const Case& c : {Case{"wave", "biped_standing", 1.0}, Case{"jumping_jacks", "biped_standing", 2.0},
                        Case{"wheelchair", "wheelchair", 1.5}}) {
    synth::SequenceOptions o;
    o.motion = c.motion;
    o.camera.image_size = cv::Size(320, 240);
    o.max_frames = 90;
    ASSERT_TRUE(synth::RenderSequence(o, dir / c.motion).ok()) << c.motion;
    auto profile = FindProfile(c.profile, test::SourceDir() / "rigs" / "profiles");
    ASSERT_TRUE(profile.ok()) << profile.status().message();
    TrackLabelOptions options;
    options.tracker.profile = *profile;
    auto r = EvaluateTracking(dir / c.motion / "front", options, eval::EvalOptions{});
    ASSERT_TRUE(r.ok()) << r.status().message();
    std::printf("%-14s %-15s average error %.1f %% (class %.1f %%); %ld tracked, %ld detected labels\n", c.motion, c.profile,
                r->report.average_error_rate_percent, r->report.average_class_error_rate_percent, r->tracked, r->detected);
    EXPECT_EQ(r->report.frames, 90);
    EXPECT_LE(r->report.average_error_rate_percent, c.max_average) << c.motion;
    // Tracking, not detection, carries the sequence once the first frame is labelled.
    EXPECT_GT(r->tracked, 10 * r->detected) << c.motion;
    if (std::string(c.profile) == "wheelchair") {
      EXPECT_FALSE(r->report.labels[3].scored);
      EXPECT_FALSE(r->report.labels[4].scored);
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(TrackAccuracy, UnknownProfileListsTheKnownOnes) {
  auto p = FindProfile("bipedd", test::SourceDir() / "rigs" / "profiles");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("bipedd"), std::string::npos);
  EXPECT_NE(p.status().message().find("biped_standing"), std::string::npos) << p.status().message();
  auto r = EvaluateTracking("/nonexistent/view", TrackLabelOptions{}, eval::EvalOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("/nonexistent/view"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::pipeline
