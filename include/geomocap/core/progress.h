// Progress of long runs on a terminal: frames done, frames per second, estimated time left.
//
// Algorithms never print; the CLI owns a Progress and feeds it. On a terminal the line is
// redrawn in place at most ten times a second; when stderr is a pipe or a file, a plain line is
// written every few seconds so that logs stay readable. Quiet mode prints nothing at all.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace geomocap {

class Progress {
 public:
  // `total` may be 0 when unknown (no ETA then). Writes to `out` (stderr by default).
  Progress(std::string label, long total, bool quiet, std::FILE* out = stderr);

  // Reports that `done` units are finished. Cheap: rate-limited.
  void Update(long done);

  // Prints the final summary line ("label: N frames in T s (F fps)") unless quiet.
  void Finish(long done);

 private:
  void Print(long done, bool final_line);

  std::string label_;
  long total_;
  bool quiet_;
  bool tty_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace geomocap
