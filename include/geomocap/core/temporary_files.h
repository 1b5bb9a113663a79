// The temporary files this process may have created (every name TemporaryPathFor hands out),
// so that a signal handler can remove them when the process must die at once: a second
// Ctrl-C or SIGTERM while the first is still being honoured kills the process, and no
// destructor runs then to remove an AtomicFile's or a video writer's temporary file.
//
// This is process-wide state on purpose: a signal handler can reach nothing else. The table
// holds kMaxRememberedTemporaries names; when it is full, the names whose files no longer exist
// (renamed into place or removed: the normal end of a temporary file) are dropped, so no
// owner has to say it is done with one.
#pragma once

#include <cstddef>
#include <filesystem>

namespace geomocap {

inline constexpr std::size_t kMaxRememberedTemporaries = 256;

// Records `path` (made absolute). A path too long for the table (PATH_MAX), or a table full of
// files that all still exist, is not recorded: its owner still removes it on every normal path.
// Thread-safe.
void RememberTemporary(const std::filesystem::path& path);

// Unlinks every recorded file that still exists. Async-signal-safe (atomics and unlink(2)
// only): meant for a signal handler about to end the process. Files already renamed into place
// are no longer under their temporary names, so they are untouched.
void RemoveTemporariesNow();

// How many names are recorded (for tests).
std::size_t RememberedTemporaryCount();

}  // namespace geomocap
