// `geomocap capture`'s arguments and run, shared by the `capture` subcommand and by `batch
// capture`, which parses each clip's options with the same definitions and runs the clips
// in-process: argument checks, the outputs opened before any work, pipeline::Capture, the
// writers, and the all-or-none commit.
#pragma once

#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "label_flags.h"
#include "geomocap/core/status.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/pipeline/pose3d.h"
#include "geomocap/segment/segmenter.h"

namespace geomocap::cli {

struct CaptureArgs {
  std::string input, side;
  std::string profile = "biped_standing", side_profile;
  std::string profiles_dir = DefaultProfilesDir();
  double height_m = 1.75;
  double fps = 0;  // 0: the video's
  std::string target = "blender";
  std::string target_map = "auto";
  std::string foot_lock = "never";  // pipeline::CleanupOptions: measured
  std::string smooth = "medium";
  std::string smoother = "butterworth";
  std::string bvh, glb, confidence, overlay, contact_sheet, report;
  std::string fbx, dae;  // our rig as binary FBX and Collada (capture_scene.h)
  bool tpose = false;    // the BVH's frame 0 the rest T-pose
  std::string method = "gauss";
  std::string background, side_background;
  int background_frames = 0;  // the first N frames show the empty scene
  int learn_frames = segment::SegmentOptions{}.background_frames;
  int ik_iterations = 0;  // 0: the fit's default
  std::string fit = "images";  // pipeline::ParsePoseFit
  std::string rig = (std::filesystem::path(DefaultRigsDir()) / "vitruvian.json").string();
  std::string rig_map = (std::filesystem::path(DefaultRigsDir()) / "maps" / "vitruvian.json").string();
  LabelFlags label;  // the frame-by-frame tracker's knobs (label_flags.h)
  bool quiet = false;
};

// The capture options and the input on `cmd` (the `capture` subcommand, or the parser batch
// capture reads each clip's options with).
void AddCaptureOptions(CLI::App* cmd, CaptureArgs* args);

// A capture command line without the program and subcommand names ("VIDEO --side S -o X.bvh"),
// parsed as `geomocap capture` parses it. InvalidArgument with CLI11's message.
StatusOr<CaptureArgs> ParseCaptureArgs(const std::vector<std::string>& tokens);

// Where a capture reports and what stops it.
struct CaptureConsole {
  std::FILE* out = stderr;          // progress, the quality summary, errors
  std::function<bool()> cancelled;  // polled per frame; true: exit 130, no output
  std::string* error = nullptr;     // set to the error's message when the run fails
};

// The whole command; returns its exit code (kExitOk, kExitFailure, kExitUsage,
// kExitInterrupted). Thread-safe: batch capture runs several at once.
int RunCapture(const CaptureArgs& args, const CaptureConsole& console);

// The BVH writer's options for our rig under a target preset (axes, names, the rig's map):
// what `capture -o` writes and `roundtrip --clip` too.
exporters::BvhExportOptions PresetBvhOptions(const exporters::TargetPreset& preset, const rig::BoneMap& map);

}  // namespace geomocap::cli
