// batch capture's summary: what became of each clip, as the Markdown table printed at the end
// (and written to --out's summary). Formatting only, tested without the binary
// (tests/cli/capture_manifest_test.cc).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "capture_manifest.h"

namespace geomocap::cli {

// What became of one clip.
struct ClipOutcome {
  enum class State { kNotStarted, kSkipped, kDone, kFailed, kInterrupted } state = State::kNotStarted;
  std::string error;  // kFailed: the first error line
  long frames = -1, lost = -1, merged = -1, inferred = -1;  // from its report; -1 when unknown
  double seconds = -1;  // wall time of the job; -1 when not run
};

// A table cell holds the first line's worth of an error; the clip's log holds all of it.
inline constexpr std::size_t kMaxTableMessageBytes = 300;

// A figure of the table: "-" when unknown (negative), else the number.
std::string Figure(long v);
// Seconds with one decimal ("4.2").
std::string Seconds(double s);

// One row per clip (`outcomes[i]` is `items[i]`'s), then a total: the counts of each state and
// the sums of the known figures. Unknown figures are "-"; a '|' in a message becomes '/', so
// the table stays a table.
std::string CaptureTable(const std::vector<CaptureItem>& items, const std::vector<ClipOutcome>& outcomes);

}  // namespace geomocap::cli
