// The self-test users can run on their own motion (`geomocap roundtrip`): a BVH clip (or a
// procedural motion) rendered by our synthesiser to colour video, front and optionally side,
// captured back from that video by pipeline::Capture, the chain `geomocap capture` runs (real
// decoding, the rendered plates as backgrounds), and compared with the rendered body's true
// points: a number for how well capture works on that kind of motion. Frames without a person
// at either end are trimmed from the clip as by capture; the truth is compared frame for frame
// from the clip's first.
//
// The cameras of a capture are uncalibrated, so each frame is aligned by the mean offset of
// the compared points before distances are taken (as EvaluatePose3d does): the figures say
// how well the pose is recovered, not where the body stands in the room.
//   end effectors 2D  head top, hand tips, toe tips in the front image plane (X, Y), in % of
//                     the subject's height: what one camera sees
//   end effectors 3D  the same points in 3D, cm: depth counts (the figure for two views)
//   elbows and knees  3D, cm
// Foot skating, on the true toes and on the captured clip with and without foot locking: a
// foot is in contact on a frame when its toe is under contact_height_m above the ground; it
// skates when it then moves more than skate_distance_m horizontally since the previous frame.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/pipeline/capture.h"
#include "geomocap/pipeline/pose3d.h"
#include "geomocap/synth/sequence.h"

namespace geomocap::pipeline {

struct RoundtripOptions {
  synth::SequenceOptions render;  // what is rendered; colour frames and video are always on
  CaptureOptions capture;         // capture.pose.height_m is set to the rendered body's height
  CleanupOptions cleanup;         // its foot_lock is ignored: both ways are measured
  // Where the sequence is rendered; kept. Empty: a temporary folder, removed afterwards.
  std::filesystem::path work_dir;
  double contact_height_m = 0.05;
  double skate_distance_m = 0.025;
  // Polled while rendering and, through the capture, per frame: true stops with Cancelled.
  std::function<bool()> cancelled;
};

struct FootSkating {
  long contact_frames = 0;    // foot-frames in contact
  double skating_share = 0;   // of those, the share that moved more than skate_distance_m
  int contacts = 0;           // runs of contact frames, two frames or more
  double slide_per_contact_cm = 0;  // mean horizontal distance from a run's first frame to its last
};

struct RoundtripResult {
  long frames = 0;
  bool two_views = false;
  std::vector<Pose3dEvalRow> rows;  // end effectors 2D (%), end effectors 3D (cm), elbows and knees (cm)
  FootSkating truth, unlocked, locked;
  long frames_lost = 0, frames_inferred = 0;  // the capture's own quality flags
  double capture_fps = 0;  // frames per second of the capture (decoding included), wall time
  // The captured clip without foot locking: what `geomocap capture` makes of the rendered video
  // with the same options (frame for frame; tests/capture checks the BVH bytes).
  rig::Clip clip;
  std::vector<std::string> warnings;  // the capture's (CaptureSummary::warnings)
};

// Renders, captures and compares. `rig` and `map`: the rig the capture poses
// (rigs/vitruvian.json). Errors name the stage: the render's, the capture's (frame), the truth.
StatusOr<RoundtripResult> RunRoundtrip(const RoundtripOptions& options, const rig::RigDefinition& rig, const rig::BoneMap& map);

// The tables, Markdown or JSON.
std::string FormatRoundtripMarkdown(const RoundtripResult& result, const std::string& title);
std::string FormatRoundtripJson(const RoundtripResult& result, const std::string& title);

}  // namespace geomocap::pipeline
