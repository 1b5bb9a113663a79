// batch capture's list of clips: the manifest file (one clip per tab-separated line) or a
// folder of videos, and the capture options every job shares or a line overrides. Parsing
// only: no video is opened and nothing is run, so tests/cli/capture_manifest_test.cc checks
// it without the binary.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/core/status.h"

namespace geomocap::cli {

// The manifest's format, shown in --help and the README.
extern const char* const kCaptureManifestHelp;

// One clip to capture.
struct CaptureItem {
  std::string name;
  std::filesystem::path front, side;  // side empty: one view
  std::vector<std::string> options;   // the manifest line's, paths resolved
  std::string origin;                 // "FILE line N" or the folder's file, for messages
};

// A token that starts an option ("-q", "--height", "--target=unity"), not a negative number.
bool LooksLikeOption(const std::string& token);

// Capture options cut into groups: an option and the values after it ("--height 1.8",
// "--target=unity", "-q"). InvalidArgument on a value that no option precedes (a stray input
// path) and on the options batch capture sets itself (-o, --glb, --report, --side, ...).
StatusOr<std::vector<std::vector<std::string>>> GroupOptions(const std::vector<std::string>& tokens);

// A job's options: every shared group the line does not override (same option name), then the
// line's own.
std::vector<std::string> MergeOptions(const std::vector<std::vector<std::string>>& shared,
                                      const std::vector<std::vector<std::string>>& own);

// A manifest line's options split at blanks; "double quotes" keep blanks in a value.
std::vector<std::string> SplitOptions(std::string_view s);

// The clips of a manifest: "name <TAB> front [<TAB> side [<TAB> options]]" per line, '#'
// comments and blank lines skipped, paths (and the files a line's options name, when they
// exist there) relative to the manifest's folder. DataError naming the file and line.
StatusOr<std::vector<CaptureItem>> LoadCaptureManifest(const std::filesystem::path& manifest);

// The clips of a folder: its visible video files (.mp4 .avi .mkv .webm .mov, any case), each
// named after its stem; not recursive, in directory order (the caller sorts).
StatusOr<std::vector<CaptureItem>> ListCaptureFolder(const std::filesystem::path& folder);

// "i/N", 0-based: this process takes the items whose sorted index k has k % N == i. False on
// anything else (N < 1, i >= N, signs, blanks, more than 9 digits).
bool ParseShard(const std::string& s, std::size_t* index, std::size_t* count);

}  // namespace geomocap::cli
