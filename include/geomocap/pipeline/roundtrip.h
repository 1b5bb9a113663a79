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
// how well the pose is recovered, not where the body stands in the room. The capture works in
// its front camera's axes (X its image right, Y its image up), so the truth is turned into
// them first (the render's yaw and pitch).
//   end effectors 2D  head top, hand tips, toe tips in the front image plane (X, Y), in % of
//                     the subject's height: what one camera sees
//   elbows and knees 2D  the same for elbows and knees
//   end effectors 3D  the same points in 3D, cm: depth counts (the figure for two views)
//   elbows and knees  3D, cm
//   pelvis heading    the angle about the vertical between the pelvis's forward (the hips'
//                     left-to-right line crossed with up) of the capture and of the truth, degrees
// Ground (the truth's contact frames: a true toe under contact_height_m above the truth's
// floor, the 5th percentile of its lowest toe, moving less than skate_distance_m a frame): the share of those frames whose lowest captured sole (heel or
// toe, 0 when standing flat as in the rest pose) lies within floor_tolerance_m of the clip's
// floor, and the captured toe's horizontal slide over each true contact of 3 frames or more.
// The fit's own quality measures (CaptureSummary): the median fitted-body IoU and label
// distance.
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
  double floor_tolerance_m = 0.02;
  // The labels the fit is given, with the trackers' silhouettes, cameras and travel either
  // way: what capture does (kTracked), or the truth's extremity tips in each view (truth.json
  // "tips") where truth.json calls them visible (kTruthVisible: a perfect labeller) or
  // everywhere (kTruthAll: the fit's own error, with nothing missing). The gap between them
  // splits the error between the labelling and the fit.
  enum class Labels { kTracked, kTruthVisible, kTruthAll };
  Labels labels = Labels::kTracked;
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
  // end effectors 2D (%), end effectors 3D (cm), elbows and knees 3D (cm), elbows and knees 2D
  // (%), pelvis heading (deg)
  std::vector<Pose3dEvalRow> rows;
  FootSkating truth, unlocked, locked;
  long true_contact_frames = 0;   // frames with a true foot planted
  double floor_share = 0;         // of those, the share with the lowest captured sole on the floor
  int true_contacts = 0;
  double slide_true_contact_cm = 0;  // the captured toe's mean slide over the true contacts
  double silhouette_iou_median = -1, label_distance_median = -1;  // CaptureSummary's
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
