#include "support/test_paths.h"

#include <unistd.h>

#include <atomic>

namespace geomocap::test {

std::filesystem::path SourceDir() { return GEOMOCAP_SOURCE_DIR; }

std::filesystem::path SharedDataDir() {
  const std::filesystem::path p = std::filesystem::path(GEOMOCAP_SHARED_DIR) / "data";
  std::error_code ec;
  return std::filesystem::is_directory(p, ec) ? p : std::filesystem::path();
}

std::filesystem::path MakeTempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  const auto dir = std::filesystem::temp_directory_path() /
                   ("geomocap-test-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

size_t CountFiles(const std::filesystem::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

}  // namespace geomocap::test
