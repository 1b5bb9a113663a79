// Sequence-level labelling: the whole clip's crucial-point candidates labelled at once, for when
// the clip is available (`geomocap track --sequence`, `batch eval --stage track --sequence`); the
// frame-by-frame tracker (bayes.h) is the default and what live use needs.
//
// The frame-by-frame tracker decides every frame from the previous one: a hand lost behind the
// body, two hands crossing or a hand passing the head, and a wrong choice is carried on; its
// left and right are those of the first detection. Here the decisions are taken over the clip:
//
//   tracklets   candidates linked frame to frame where the link is unambiguous: the nearest
//               candidate to the tracklet's predicted position (constant velocity), within a
//               gate, and clearly nearer than the next (a tracklet ends at a crossing, where
//               two candidates merge or one splits, rather than guess; cut_events)
//   paths       per class (head, then feet, then hands: the thesis's order of reliability,
//               3.2.2), the best set of at most one (head) or two (hands, feet) disjoint chains
//               of tracklets, by min-cost flow over the tracklets ordered in time: a tracklet's
//               cost is the sum over its frames of -log(p(z|w) / delta_2), the thesis's prior
//               maps (3.3.1) against its noise threshold (eq 3.17), so that a candidate is worth
//               labelling when its class explains it better than noise; chaining two tracklets
//               across a gap of up to max_gap_frames costs the squared miss of the first one's
//               predicted position in units that grow with the gap (a random walk, eq 3.4)
//   sides       left or right decided once per path, by the prior maps' side over every frame
//               of it, not per frame: a person who turns through profile keeps the identities
//               continuity gives; for the feet also by their depth order off the front (the
//               nearer foot is the lower one, on the side the toes point away from on screen)
//   faint       hand and foot frames of intensity below min_intensity x h (m_a) are left
//               unlabelled: a hand held against the body leaves an elbow's faint maximum
//
// Per-frame exclusivity holds by construction: a tracklet is one label's at most, and a path
// never holds two tracklets at one frame. Memory is linear in the clip's length (the
// candidates and the tracklets); the work is a few passes over them plus the flows, whose
// graphs have one node per tracklet.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "geomocap/label/bayes.h"

namespace geomocap::label {

struct SequenceOptions {
  TrackingProfile profile = DefaultProfile();
  // Linking frame to frame. A candidate continues a tracklet when it lies within
  // link_gate x h + link_speed x the tracklet's speed of its predicted position, and the next
  // nearest lies at least ambiguity_ratio times farther (both ways: the tracklet's second
  // candidate, the candidate's second tracklet).
  double link_gate = 0.1;
  double link_speed = 0.5;
  double ambiguity_ratio = 1.5;
  // A link is also cut where two points merge or one splits: its candidate lies within the
  // gate of a tracklet ending there, or its tracklet's gate holds a candidate starting a
  // tracklet there (feet crossing in a turn: the nearest is not the one that continues). The
  // paths then decide which piece goes on; true measured better on the two suites' means.
  bool cut_events = true;
  // Chaining tracklets into a path: across at most max_gap_frames missing frames; the first
  // tracklet's predicted position misses the second's start by d, which costs
  // (d / (join_sigma x h x sqrt(gap)))^2 / 2 + gap_cost x (gap - 1), no chaining beyond
  // join_reach of those units.
  int max_gap_frames = 15;
  double join_sigma = 0.04;
  double gap_cost = 0.2;
  double join_reach = 3.5;
  // ... plus (dv / (join_velocity_sigma x h))^2 / (2 gap) for the change of velocity dv (pixels
  // per frame) from the first tracklet's end to the second's start.
  double join_velocity_sigma = 0.015;
  // Every path's start and end, and so every break: fewer, longer paths.
  double path_cost = 3.0;
  // p(z|w) below this floor counts as this (-log of 0 is no cost at all).
  double min_likelihood = 1e-3;
  // A frame's say on a piece's side: log p(z|left) / p(z|right) within +-side_evidence.
  double side_evidence = 0.02;
  // The feet's depth order (off the front: the nearer foot is the lower one, the nearer side
  // the one the toes point away from on screen): a frame's say on the feet's side is
  // depth_gain x (height difference, x h) x (the feet's offset from the CoG, x h), within
  // +-depth_evidence; 0 = off.
  double depth_gain = 10;
  double depth_evidence = 0.05;
  // A hand or foot is labelled only on candidates of intensity >= min_intensity x h (the
  // thesis's m_a, eq 3.13): a hand held against the body leaves a faint maximum (an elbow, a
  // fold of cloth) that its tracklet would otherwise carry; such frames stay unlabelled.
  double min_intensity = 0.03;
  // Joined feet (thesis 2.3.3): a foot missing from its path while the other foot's point lies
  // within joined_feet x h of where the path puts it (interpolated over the gap) is that point.
  double joined_feet = 0.08;

  bool IsValid(std::string* error) const;
};

struct SequenceSummary {
  int frames = 0;
  int tracklets = 0;
  std::array<int, kNumClasses> tracklets_per_label{};  // tracklets each label's path chained
  int side_decisions = 0;  // paths whose side was decided (a pair of paths: one decision)
  long joined_feet = 0;    // frames where one point labels both feet
};

// Labels every frame of `frames` (in order, one observation per frame: BayesTracker's input).
// `out` gets one TrackedFrame per observation, its frame number copied; a present label is
// kTracked with the candidate index as source (kInferred for a joined foot, the other foot's
// candidate). Never fails on data: frames without a silhouette or candidates get no labels.
// InvalidArgument for invalid options.
Status LabelSequence(std::span<const BayesObservation> frames, const SequenceOptions& options, std::vector<TrackedFrame>* out,
                     SequenceSummary* summary = nullptr);

}  // namespace geomocap::label
