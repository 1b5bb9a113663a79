#include "geomocap/core/temporary_files.h"

#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <system_error>

namespace geomocap {
namespace {

// A slot is free (0), being written (1) or holds a name (2). The handler reads only slots in
// state 2; writers take a slot from 0 to 1 under the mutex, fill it, then publish it as 2.
struct Slot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};

Slot g_slots[kMaxRememberedTemporaries];
std::mutex g_mutex;  // writers only; never taken in the handler

// A free slot, freeing those whose file is gone when none is; nullptr when every recorded
// file still exists. Called with g_mutex held.
Slot* FreeSlot() {
  for (Slot& s : g_slots) {
    if (s.state.load() == 0) return &s;
  }
  Slot* found = nullptr;
  for (Slot& s : g_slots) {
    struct stat st {};
    if (s.state.load() == 2 && ::lstat(s.path, &st) != 0) {
      s.state.store(0);
      if (found == nullptr) found = &s;
    }
  }
  return found;
}

}  // namespace

void RememberTemporary(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  const std::string& text = (ec ? path : absolute).native();
  if (text.empty() || text.size() >= PATH_MAX) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  Slot* slot = FreeSlot();
  if (slot == nullptr) return;
  slot->state.store(1);
  std::memcpy(slot->path, text.c_str(), text.size() + 1);
  slot->state.store(2);
}

void RemoveTemporariesNow() {
  for (Slot& s : g_slots) {
    if (s.state.load() == 2) ::unlink(s.path);
  }
}

std::size_t RememberedTemporaryCount() {
  std::size_t n = 0;
  for (const Slot& s : g_slots) {
    if (s.state.load() == 2) ++n;
  }
  return n;
}

}  // namespace geomocap
