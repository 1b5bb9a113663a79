// What every geomocap subcommand shares when it talks to the user: one error path, "geomocap
// COMMAND: error: MESSAGE" with the exit code that goes with it, and messages cut to a length a
// terminal can show (a 50 MB one-line file quoted in an error must not become 50 MB of stderr).
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

#include <opencv2/core/types.hpp>

#include "commands.h"
#include "geomocap/core/status.h"

namespace geomocap::cli {

// Longest message printed, in bytes: enough for several full paths and a quoted line.
inline constexpr std::size_t kMaxMessageBytes = 2000;

// `message` when it is at most `max_bytes` long; else its first `max_bytes` bytes (never
// splitting a UTF-8 sequence) and " ... (N more bytes)".
std::string CutMessage(std::string_view message, std::size_t max_bytes = kMaxMessageBytes);

// Prints "geomocap COMMAND: error: MESSAGE" (cut) on `out` and returns kExitFailure: bad data,
// I/O errors. `command` is the subcommand as typed ("capture", "batch capture").
int Fail(std::string_view command, const Status& status, std::FILE* out = stderr);

// The same for a command line that cannot work whatever the files hold: returns kExitUsage.
int Usage(std::string_view command, const Status& status, std::FILE* out = stderr);

// Prints "COMMAND: warning: MESSAGE" (cut) on `out`.
void Warn(std::string_view command, std::string_view message, std::FILE* out = stderr);

// Frames smaller than this give no silhouette worth the name (the segmenters work on 4x4 blocks
// and clean up with openings of several pixels; at 16x16 a person is a few blocks): pixels.
inline constexpr int kMinFrameSide = 32;

// DataError naming `what` ("video 'take.mp4'") when `size` is below kMinFrameSide on a side.
Status CheckFrameSize(const std::string& what, cv::Size size);

}  // namespace geomocap::cli
