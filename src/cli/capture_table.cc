#include "capture_table.h"

#include <algorithm>
#include <cstdio>

#include "common.h"

namespace geomocap::cli {
std::string Figure(long v) { return v < 0 ? "-" : std::to_string(v); }

std::string Seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", s);
  return b;
}

std::string CaptureTable(const std::vector<CaptureItem>& items, const std::vector<ClipOutcome>& outcomes) {
  std::string md = "| clip | status | frames | seconds | lost | merged | inferred |\n| --- | --- | ---: | ---: | ---: | ---: | ---: |\n";
  size_t done = 0, skipped = 0, failed = 0, other = 0;
  long frames = 0, lost = 0, merged = 0, inferred = 0;
  double seconds = 0;
  char line[1024];
  for (std::size_t i = 0; i < items.size(); ++i) {
    const ClipOutcome& o = outcomes[i];
    std::string status;
    switch (o.state) {
      case ClipOutcome::State::kDone: status = "done"; ++done; break;
      case ClipOutcome::State::kSkipped: status = "skipped"; ++skipped; break;
      case ClipOutcome::State::kFailed: status = "FAILED: " + CutMessage(o.error, kMaxTableMessageBytes); ++failed; break;
      case ClipOutcome::State::kInterrupted: status = "interrupted"; ++other; break;
      case ClipOutcome::State::kNotStarted: status = "not started"; ++other; break;
    }
    for (char& c : status) c = c == '|' ? '/' : c;  // keep the table a table
    frames += std::max(0L, o.frames);
    lost += std::max(0L, o.lost);
    merged += std::max(0L, o.merged);
    inferred += std::max(0L, o.inferred);
    seconds += std::max(0.0, o.seconds);
    const std::string secs = o.seconds < 0 ? "-" : Seconds(o.seconds);
    std::snprintf(line, sizeof line, "| %s | %s | %s | %s | %s | %s | %s |\n", items[i].name.c_str(), status.c_str(), Figure(o.frames).c_str(),
                  secs.c_str(), Figure(o.lost).c_str(), Figure(o.merged).c_str(), Figure(o.inferred).c_str());
    md += line;
  }
  std::string counts = std::to_string(done) + " done, " + std::to_string(skipped) + " skipped, " + std::to_string(failed) + " FAILED";
  if (other > 0) counts += ", " + std::to_string(other) + " interrupted or not started";
  std::snprintf(line, sizeof line, "| total (%zu) | %s | %ld | %.1f | %ld | %ld | %ld |\n", items.size(), counts.c_str(), frames, seconds, lost,
                merged, inferred);
  md += line;
  return md;
}

}  // namespace geomocap::cli
