// The content hashes of batch capture's resume stamps: XXH64 (seed 0) from Debian's libxxhash,
// the reference implementation, so a stamp is the value any xxHash tool gives for the same bytes
// (`xxhsum -H1 video.mp4`). Stamps written before, by the hand-written XXH64 this replaces,
// hold the same values (tests/cli/cli_common_test.cc checks both against the published vectors).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "geomocap/core/status.h"

namespace geomocap::cli {

// Streaming XXH64.
class Xxh64 {
 public:
  explicit Xxh64(uint64_t seed = 0);
  ~Xxh64();
  Xxh64(const Xxh64&) = delete;
  Xxh64& operator=(const Xxh64&) = delete;

  void Update(const void* data, size_t size);
  void Update(std::string_view s) { Update(s.data(), s.size()); }
  uint64_t Digest() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// 16 lower-case hex digits.
std::string Hex64(uint64_t v);

// The XXH64 of a file's bytes, read in 4 MiB blocks. Errors name the file.
StatusOr<uint64_t> HashFile(const std::filesystem::path& path);

}  // namespace geomocap::cli
