// Where tests find their data, and the skip rule for third-party data.
#pragma once

#include <filesystem>
#include <string>

namespace geomocap::test {

// The project's source tree (tests/data, examples/...).
std::filesystem::path SourceDir();

// ../shared/data when present, else an empty path. Tests that need it call
// GEOMOCAP_SKIP_WITHOUT_SHARED() first.
std::filesystem::path SharedDataDir();

// A fresh, empty directory under the system temp dir, removed by the caller if wanted.
std::filesystem::path MakeTempDir(const std::string& tag);

// Entries directly in `dir` (files and folders, hidden ones included): the check that a failed
// run left no partial or temporary file behind.
size_t CountFiles(const std::filesystem::path& dir);

}  // namespace geomocap::test

#define GEOMOCAP_SKIP_WITHOUT_SHARED()                                                         \
  do {                                                                                         \
    if (::geomocap::test::SharedDataDir().empty())                                             \
      GTEST_SKIP() << "../shared/data is absent (fresh clone): third-party data test skipped"; \
  } while (false)
