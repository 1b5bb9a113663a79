// The sequence labeller on constructed clips where deciding frame by frame fails: hands that
// cross and uncross, a hand passing the head, feet joining and parting, a hand lost for ten
// frames, a turn; each scored against the known identity of every candidate, beside the
// frame-by-frame tracker on the same clip.
#include "geomocap/label/sequence.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include <gtest/gtest.h>

#include "upright_figure.h"

namespace geomocap::label {
namespace {

using testing::kHead, testing::kLeftHand, testing::kRightHand, testing::kLeftFoot, testing::kRightFoot, testing::Upright;

// Where each extremity is at frame f (nullopt: no candidate for it), its candidates in a fixed
// order, so that the truth of every candidate is known.
using Tips = std::array<std::optional<ImagePoint>, kNumClasses>;
struct Clip {
  std::vector<BayesObservation> frames;
  std::vector<std::array<int, kNumClasses>> truth;  // per frame, label -> candidate index (-1: none)
};

// `merge`: pairs of labels whose tips are within 3 px give one candidate (extraction would see
// one maximum), owned by both.
Clip Make(int n, const std::function<Tips(int)>& tips) {
  Clip clip;
  for (int f = 0; f < n; ++f) {
    BayesObservation o;
    o.frame = f;
    o.has_silhouette = true;
    o.measures = Upright();
    std::array<int, kNumClasses> truth;
    truth.fill(-1);
    const Tips t = tips(f);
    for (int k = 0; k < kNumClasses; ++k) {
      if (!t[static_cast<size_t>(k)]) continue;
      const ImagePoint p = *t[static_cast<size_t>(k)];
      int same = -1;
      for (size_t c = 0; c < o.candidates.size(); ++c) {
        if (std::hypot(o.candidates[c].position.x - p.x, o.candidates[c].position.y - p.y) < 3) same = static_cast<int>(c);
      }
      if (same < 0) {
        same = static_cast<int>(o.candidates.size());
        o.candidates.push_back(Candidate{p, 40, same});
      }
      truth[static_cast<size_t>(k)] = same;
    }
    clip.frames.push_back(o);
    clip.truth.push_back(truth);
  }
  return clip;
}

// Frames where label k is on a candidate other than its own (or absent while its own exists).
struct Score {
  std::array<int, kNumClasses> wrong{};
  int total() const {
    int s = 0;
    for (int w : wrong) s += w;
    return s;
  }
};

Score Judge(const Clip& clip, const std::vector<TrackedFrame>& out) {
  Score s;
  for (size_t f = 0; f < clip.frames.size(); ++f) {
    for (int k = 0; k < kNumClasses; ++k) {
      const int want = clip.truth[f][static_cast<size_t>(k)];
      const TrackedLabel& l = out[f].labels[static_cast<size_t>(k)];
      const bool present = l.state != LabelState::kNone;
      bool right;
      if (want < 0) {
        right = !present;
      } else {
        const ImagePoint p = clip.frames[f].candidates[static_cast<size_t>(want)].position;
        right = present && std::hypot(static_cast<double>(l.position.x - p.x), static_cast<double>(l.position.y - p.y)) < 0.5;
      }
      if (!right) ++s.wrong[static_cast<size_t>(k)];
    }
  }
  return s;
}

Score RunSequence(const Clip& clip, SequenceSummary* summary = nullptr) {
  std::vector<TrackedFrame> out;
  EXPECT_TRUE(LabelSequence(clip.frames, SequenceOptions{}, &out, summary).ok());
  EXPECT_EQ(out.size(), clip.frames.size());
  return Judge(clip, out);
}

Score RunGreedy(const Clip& clip) {
  BayesTracker tracker{TrackerOptions{}};
  std::vector<TrackedFrame> out(clip.frames.size());
  for (size_t f = 0; f < clip.frames.size(); ++f) tracker.Step(clip.frames[f], &out[f]);
  return Judge(clip, out);
}

void Report(const char* what, const Score& greedy, const Score& sequence) {
  std::printf("%-34s wrong label-frames: frame by frame %3d, sequence %3d\n", what, greedy.total(), sequence.total());
}

ImagePoint Lerp(ImagePoint a, ImagePoint b, double t) {
  return {static_cast<float>(static_cast<double>(a.x) + static_cast<double>(b.x - a.x) * t),
          static_cast<float>(static_cast<double>(a.y) + static_cast<double>(b.y - a.y) * t)};
}

// The star: the subject's left hand on the image's right (facing the camera).
const ImagePoint kHeadTip{160, 22}, kLeftHandTip{240, 60}, kRightHandTip{80, 60}, kLeftFootTip{200, 218}, kRightFootTip{120, 218};

Tips Star() { return {kHeadTip, kLeftHandTip, kRightHandTip, kLeftFootTip, kRightFootTip}; }

TEST(SequenceLabeller, AStillStarIsLabelledEveryFrame) {
  const Clip clip = Make(30, [](int) { return Star(); });
  SequenceSummary summary;
  const Score s = RunSequence(clip, &summary);
  EXPECT_EQ(s.total(), 0);
  EXPECT_EQ(summary.tracklets, 5);
  EXPECT_EQ(summary.side_decisions, 2);
}

TEST(SequenceLabeller, HandsThatCrossAndUncrossKeepTheirNames) {
  // Both hands sweep across the body, pass each other at frame 15 (one candidate for both), stay
  // crossed for 6 frames, and sweep back, passing again at frame 31: 60 frames, the hands on the
  // other side for 16 of them, where the prior maps name them the other way round.
  const Clip clip = Make(60, [](int f) {
    Tips t = Star();
    // The left hand's x: 240 -> 80 over frames 10..20, back 80 -> 240 over 26..36.
    auto x_of = [](int k, double from, double to) {
      if (k < 10) return from;
      if (k < 20) return from + (to - from) * (k - 10) / 10.0;
      if (k < 26) return to;
      if (k < 36) return to + (from - to) * (k - 26) / 10.0;
      return from;
    };
    t[kLeftHand] = ImagePoint{static_cast<float>(x_of(f, 240, 80)), 70};
    t[kRightHand] = ImagePoint{static_cast<float>(x_of(f, 80, 240)), 70};
    return t;
  });
  const Score greedy = RunGreedy(clip), sequence = RunSequence(clip);
  Report("hands crossing and uncrossing", greedy, sequence);
  EXPECT_LE(sequence.wrong[kLeftHand] + sequence.wrong[kRightHand], 4);  // the merged frames at most
  EXPECT_LT(sequence.total(), greedy.total());
}

TEST(SequenceLabeller, AHandPassingTheHeadDoesNotTakeTheHeadsName) {
  // The right hand rises from the side, passes right by the head (frames 18-22 at its tip) and
  // goes on to the other side, then back down.
  const Clip clip = Make(50, [](int f) {
    Tips t = Star();
    const double a = std::clamp((f - 5) / 30.0, 0.0, 1.0);  // 0 .. 1 over frames 5..35
    // An arc from the right hand's rest (80, 60) over the head (160, 24) to (230, 50).
    const double x = 80 + 150 * a, y = 60 - 36 * std::sin(3.14159265 * a) - 10 * a;
    t[kRightHand] = ImagePoint{static_cast<float>(x), static_cast<float>(y)};
    return t;
  });
  const Score greedy = RunGreedy(clip), sequence = RunSequence(clip);
  Report("a hand passing the head", greedy, sequence);
  EXPECT_LE(sequence.wrong[kHead], 3);
  EXPECT_LE(sequence.total(), 6);
  EXPECT_LE(sequence.total(), greedy.total());
}

TEST(SequenceLabeller, FeetJoiningAndPartingAreOnePointForBothThenTwo) {
  // The feet come together over frames 10..20, stay together (one candidate) until 30, part.
  const Clip clip = Make(45, [](int f) {
    Tips t = Star();
    const double a = f < 10 ? 0 : f < 20 ? (f - 10) / 10.0 : f < 30 ? 1.0 : std::max(0.0, 1 - (f - 30) / 10.0);
    t[kLeftFoot] = Lerp(kLeftFootTip, ImagePoint{160, 218}, a);
    t[kRightFoot] = Lerp(kRightFootTip, ImagePoint{160, 218}, a);
    return t;
  });
  SequenceSummary summary;
  const Score sequence = RunSequence(clip, &summary);
  const Score greedy = RunGreedy(clip);
  Report("feet joining and parting", greedy, sequence);
  EXPECT_EQ(sequence.wrong[kLeftFoot] + sequence.wrong[kRightFoot], 0);
  EXPECT_GT(summary.joined_feet, 5);
}

TEST(SequenceLabeller, AHandLostForTenFramesComesBackUnderItsName) {
  // The left hand disappears (hidden behind the body) for frames 15..24 and comes back lower,
  // having moved on; a noise candidate sits near where the right hand would be meanwhile.
  Clip clip = Make(40, [](int f) {
    Tips t = Star();
    const double a = f / 40.0;
    t[kLeftHand] = ImagePoint{static_cast<float>(240 - 40 * a), static_cast<float>(60 + 30 * a)};
    if (f >= 15 && f < 25) t[kLeftHand].reset();
    return t;
  });
  const Score greedy = RunGreedy(clip), sequence = RunSequence(clip);
  Report("a hand lost for ten frames", greedy, sequence);
  EXPECT_EQ(sequence.total(), 0);
}

TEST(SequenceLabeller, ATurnThroughProfileKeepsTheNamesContinuityGives) {
  // The subject turns from facing the camera to facing away: the hands close in on the torso
  // axis (profile, frames 30..40: one candidate) and open again on the other sides, where the
  // prior maps, drawn for a subject facing the camera, name them the other way round.
  const Clip clip = Make(60, [](int f) {
    Tips t = Star();
    const double a = f < 25 ? 0 : f < 45 ? (f - 25) / 20.0 : 1.0;  // 0 .. 1 over the turn
    const double spread = 80 * std::cos(3.14159265 * a);            // the left hand's offset from the axis
    t[kLeftHand] = ImagePoint{static_cast<float>(160 + spread), 60};
    t[kRightHand] = ImagePoint{static_cast<float>(160 - spread), 60};
    return t;
  });
  const Score greedy = RunGreedy(clip), sequence = RunSequence(clip);
  Report("a turn through profile", greedy, sequence);
  EXPECT_LE(sequence.wrong[kLeftHand] + sequence.wrong[kRightHand], 10);  // the profile frames at most
}

TEST(SequenceLabeller, FeetSeenFromTheSideTakeTheirSidesFromTheDepthOrder) {
  // A subject in profile, standing: the feet ahead of the CoG on screen (the toes point the way
  // the body faces), the nearer foot lower in the image. Facing image-left shows the left side,
  // so the lower foot is the left one; facing image-right, the right one. In both cases the
  // prior maps (drawn facing the camera) say the other way round by image x.
  for (const bool facing_left : {true, false}) {
    const float near_x = facing_left ? 138.0f : 182.0f, far_x = facing_left ? 146.0f : 174.0f;
    const Clip clip = Make(40, [&](int) {
      Tips t = Star();
      t[kLeftHand] = ImagePoint{facing_left ? 130.0f : 190.0f, 120};
      t[kRightHand].reset();
      t[facing_left ? kLeftFoot : kRightFoot] = ImagePoint{near_x, 218};
      t[facing_left ? kRightFoot : kLeftFoot] = ImagePoint{far_x, 206};
      return t;
    });
    std::vector<TrackedFrame> out;
    ASSERT_TRUE(LabelSequence(clip.frames, SequenceOptions{}, &out).ok());
    const Score with_depth = Judge(clip, out);
    EXPECT_EQ(with_depth.wrong[kLeftFoot] + with_depth.wrong[kRightFoot], 0) << facing_left;
    SequenceOptions no_depth;
    no_depth.depth_gain = 0;
    ASSERT_TRUE(LabelSequence(clip.frames, no_depth, &out).ok());
    const Score without = Judge(clip, out);
    EXPECT_EQ(without.wrong[kLeftFoot] + without.wrong[kRightFoot], 80) << facing_left;  // the maps alone: swapped
  }
}

TEST(SequenceLabeller, AFaintMaximumOnAHandsTrackIsNotLabelled) {
  // The left hand comes in against the body for frames 10..19: its maximum fades to 2 px of
  // dynamics (0.01 h), where an elbow or a fold would be, while its tracklet goes on.
  Clip clip = Make(30, [](int) { return Star(); });
  for (int f = 10; f < 20; ++f) {
    const int c = clip.truth[static_cast<size_t>(f)][kLeftHand];
    clip.frames[static_cast<size_t>(f)].candidates[static_cast<size_t>(c)].intensity = 2;
    clip.truth[static_cast<size_t>(f)][kLeftHand] = -1;  // not to be labelled
  }
  EXPECT_EQ(RunSequence(clip).total(), 0);
  SequenceOptions o;
  o.min_intensity = 0;
  std::vector<TrackedFrame> out;
  ASSERT_TRUE(LabelSequence(clip.frames, o, &out).ok());
  EXPECT_EQ(Judge(clip, out).wrong[kLeftHand], 10);  // without the floor: labelled
}

TEST(SequenceLabeller, NoiseCandidatesAreLeftUnlabelled) {
  // Two specks of noise each frame at random places inside the body.
  uint32_t seed = 1;
  auto rnd = [&seed]() {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<float>(seed >> 8) / static_cast<float>(1u << 24);
  };
  Clip clip = Make(40, [](int) { return Star(); });
  for (BayesObservation& o : clip.frames) {
    for (int k = 0; k < 2; ++k) o.candidates.push_back(Candidate{{140 + 40 * rnd(), 90 + 60 * rnd()}, 5, 0});
  }
  EXPECT_EQ(RunSequence(clip).total(), 0);
}

TEST(SequenceLabeller, EmptyAndDegenerateInputGiveDefinedFrames) {
  std::vector<TrackedFrame> out;
  ASSERT_TRUE(LabelSequence({}, SequenceOptions{}, &out).ok());
  EXPECT_TRUE(out.empty());
  std::vector<BayesObservation> frames(3);
  frames[1].has_silhouette = true;  // zero height, no candidates
  frames[2].has_silhouette = true;
  frames[2].measures = Upright();
  frames[2].candidates.push_back(Candidate{{std::nanf(""), 5}, 10, 0});
  ASSERT_TRUE(LabelSequence(frames, SequenceOptions{}, &out).ok());
  ASSERT_EQ(out.size(), 3u);
  for (const TrackedFrame& f : out) {
    for (int k = 0; k < kNumClasses; ++k) EXPECT_FALSE(f.present(k));
  }
  SequenceOptions bad;
  bad.link_gate = 0;
  EXPECT_FALSE(LabelSequence(frames, bad, &out).ok());
  bad = SequenceOptions{};
  bad.profile.classes[kHead].map_sigma = {0, 1};
  const Status s = LabelSequence(frames, bad, &out);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("profile"), std::string::npos) << s.message();
}

TEST(SequenceLabeller, AProfileWithoutFeetLabelsNoFeet) {
  SequenceOptions o;
  o.profile.classes[kLeftFoot].enabled = false;
  o.profile.classes[kRightFoot].enabled = false;
  const Clip clip = Make(20, [](int) { return Star(); });
  std::vector<TrackedFrame> out;
  ASSERT_TRUE(LabelSequence(clip.frames, o, &out).ok());
  for (const TrackedFrame& f : out) {
    EXPECT_FALSE(f.present(kLeftFoot));
    EXPECT_FALSE(f.present(kRightFoot));
    EXPECT_TRUE(f.present(kHead));
    EXPECT_TRUE(f.present(kLeftHand));
  }
}

}  // namespace
}  // namespace geomocap::label
