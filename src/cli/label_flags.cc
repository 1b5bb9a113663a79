#include "label_flags.h"

namespace geomocap::cli {

void AddTrackerFlags(CLI::App* cmd, LabelFlags* f) {
  cmd->add_option("--track-min-intensity", f->track_min_intensity,
                  "Frame by frame: follow a hand or foot only onto crucial points of intensity >= this (x silhouette height; "
                  "a hand against the body leaves a faint maximum)")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  cmd->add_option("--head-first-after", f->head_first_after,
                  "Frame by frame: a head lost for N frames is detected before the hands are tracked (0 = never, the thesis's order)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
}

void AddSequenceFlags(CLI::App* cmd, LabelFlags* f) {
  cmd->add_option("--min-intensity", f->min_intensity,
                  "With --sequence: label hands and feet only on crucial points of intensity >= this (x silhouette height)")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  cmd->add_option("--max-gap", f->max_gap_frames, "With --sequence: chain tracklets across at most N missing frames")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--link-gate", f->link_gate,
                  "With --sequence: link a crucial point to a tracklet within this distance of its prediction (x silhouette height)")
      ->check(CLI::Range(0.001, 0.99))
      ->capture_default_str();
  cmd->add_option("--path-cost", f->path_cost, "With --sequence: the cost of every path's start and end (higher: fewer, longer paths)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--depth-gain", f->depth_gain,
                  "With --sequence: the say of the feet's depth order on their sides, off the front (0 = off)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
}

void ApplyTrackerFlags(const LabelFlags& f, label::TrackerOptions* o) {
  o->track_min_intensity = f.track_min_intensity;
  o->head_first_after = f.head_first_after;
}

void ApplySequenceFlags(const LabelFlags& f, label::SequenceOptions* o) {
  o->min_intensity = f.min_intensity;
  o->max_gap_frames = f.max_gap_frames;
  o->link_gate = f.link_gate;
  o->path_cost = f.path_cost;
  o->depth_gain = f.depth_gain;
}

}  // namespace geomocap::cli
