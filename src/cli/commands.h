// The geomocap command line: each subcommand registers its options and, when chosen, the
// function that runs it. Commands only parse and wire stages together.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace geomocap::cli {

// Set by the chosen subcommand's callback; returns the process exit code.
using Runner = std::function<int()>;

void AddFeaturesCommand(CLI::App& app, Runner* runner);
void AddEvalCommand(CLI::App& app, Runner* runner);
void AddSynthCommand(CLI::App& app, Runner* runner);
void AddBatchCommand(CLI::App& app, Runner* runner);
void AddLabelCommand(CLI::App& app, Runner* runner);
void AddTrackCommand(CLI::App& app, Runner* runner);
void AddSegmentCommand(CLI::App& app, Runner* runner);
void AddTrack3dCommand(CLI::App& app, Runner* runner);
void AddRetargetCommand(CLI::App& app, Runner* runner);  // and "rig inspect"
void AddCaptureCommand(CLI::App& app, Runner* runner);
void AddRoundtripCommand(CLI::App& app, Runner* runner);
void AddCheckCommand(CLI::App& app, Runner* runner);
void AddViewCommand(CLI::App& app, Runner* runner);
void AddLiveCommand(CLI::App& app, Runner* runner);

// Where rig data lives: $GEOMOCAP_RIGS_DIR when set, else an installed command's
// <prefix>/share/geomocap/rigs, else the source tree's rigs/ (compiled in); the tracking
// profiles are in its profiles/.
std::string DefaultRigsDir();
std::string DefaultProfilesDir();

// --view-scale for the commands that fuse two views (track3d, eval): what each view is
// normalised by (pipeline::Track3dOptions::Scale), `*value` defaulting to the library's.
void AddViewScaleOption(CLI::App* cmd, std::string* value);

// Exit codes shared by every command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    // bad input data, I/O errors
inline constexpr int kExitUsage = 2;      // bad command line (CLI11's own code is 105+)
inline constexpr int kExitInterrupted = 130;

}  // namespace geomocap::cli
