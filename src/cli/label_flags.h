// The labelling options `track` and `capture` share on the command line: the frame-by-frame
// tracker's (label/bayes.h) and the sequence labeller's (label/sequence.h) main knobs, with the
// structs' defaults shown in --help. CLI11 checks each value's range; the option structs'
// IsValid checks the rest when the run starts.
#pragma once

#include <CLI/CLI.hpp>

#include "geomocap/label/bayes.h"
#include "geomocap/label/sequence.h"

namespace geomocap::cli {

struct LabelFlags {
  double track_min_intensity = label::TrackerOptions{}.track_min_intensity;
  int head_first_after = label::TrackerOptions{}.head_first_after;
  double min_intensity = label::SequenceOptions{}.min_intensity;
  int max_gap_frames = label::SequenceOptions{}.max_gap_frames;
  double link_gate = label::SequenceOptions{}.link_gate;
  double path_cost = label::SequenceOptions{}.path_cost;
  double depth_gain = label::SequenceOptions{}.depth_gain;
};

// --track-min-intensity, --head-first-after.
void AddTrackerFlags(CLI::App* cmd, LabelFlags* flags);
// --min-intensity, --max-gap, --link-gate, --path-cost, --depth-gain.
void AddSequenceFlags(CLI::App* cmd, LabelFlags* flags);

void ApplyTrackerFlags(const LabelFlags& flags, label::TrackerOptions* options);
void ApplySequenceFlags(const LabelFlags& flags, label::SequenceOptions* options);

}  // namespace geomocap::cli
