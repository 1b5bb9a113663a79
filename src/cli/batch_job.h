// batch capture's per-clip files: where a clip's outputs go, the figures its report gives the
// summary table, and the clean-up after a failed or interrupted job. File work only, tested
// without the binary (tests/cli/batch_job_test.cc).
#pragma once

#include <filesystem>
#include <string>

#include "capture_table.h"

namespace geomocap::cli {

// A clip's files in the output folder: NAME.bvh, NAME.glb, NAME.report.json, NAME.log (the
// command line, then the capture's messages) and NAME.done (the stamp of a finished job).
struct ClipPaths {
  std::filesystem::path bvh, glb, report, log, done;
};
ClipPaths PathsFor(const std::filesystem::path& out, const std::string& name);

// The frame count and the lost, merged and inferred frames of a capture report into `o`; those
// the report lacks (or a report that is no JSON object) leave their -1.
void ReadReportFigures(const std::filesystem::path& report, ClipOutcome* o);

// Removes what a failed or interrupted job may have left: its outputs (the earlier run's too,
// no longer vouched for) and any temporary file of this process for them (TemporaryPathFor's
// ".STEM.tmp-PID-N.EXT"; the capture removes its own, this catches any it could not). The log
// stays: it says why.
void RemoveJobLeftovers(const std::filesystem::path& out, const std::string& name);

// This binary's path, for the command line each log starts with.
std::string ExecutablePath();

// `s` as one shell word: unchanged when it holds only safe characters, else single-quoted.
std::string ShellQuote(const std::string& s);

}  // namespace geomocap::cli
