#include "geomocap/core/progress.h"

#include <unistd.h>

namespace geomocap {

Progress::Progress(std::string label, long total, bool quiet, std::FILE* out)
    : label_(std::move(label)),
      total_(total),
      quiet_(quiet),
      tty_(out != nullptr && ::isatty(::fileno(out)) == 1),
      out_(out),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void Progress::Update(long done) {
  if (quiet_ || out_ == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  const auto interval = tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000);
  if (now - last_print_ < interval) return;
  last_print_ = now;
  Print(done, false);
}

void Progress::Finish(long done) {
  if (quiet_ || out_ == nullptr) return;
  Print(done, true);
}

void Progress::Print(long done, bool final_line) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fps = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  char line[256];
  if (final_line) {
    std::snprintf(line, sizeof line, "%s: %ld frames in %.2f s (%.1f fps)", label_.c_str(), done,
                  elapsed, fps);
  } else if (total_ > 0 && fps > 0) {
    const double eta = static_cast<double>(total_ - done) / fps;
    std::snprintf(line, sizeof line, "%s: %ld/%ld frames  %.1f fps  ETA %.1f s", label_.c_str(),
                  done, total_, fps, eta);
  } else {
    std::snprintf(line, sizeof line, "%s: %ld frames  %.1f fps", label_.c_str(), done, fps);
  }
  if (tty_) {
    std::fprintf(out_, "\r\033[K%s%s", line, final_line ? "\n" : "");
  } else {
    std::fprintf(out_, "%s\n", line);
  }
  std::fflush(out_);
}

}  // namespace geomocap
