#include "file_hash.h"

#include <xxhash.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace geomocap::cli {

struct Xxh64::State {
  XXH64_state_t* s = XXH64_createState();
  ~State() { XXH64_freeState(s); }
};

Xxh64::Xxh64(uint64_t seed) : state_(std::make_unique<State>()) { XXH64_reset(state_->s, seed); }
Xxh64::~Xxh64() = default;

void Xxh64::Update(const void* data, size_t size) { XXH64_update(state_->s, data, size); }

uint64_t Xxh64::Digest() const { return XXH64_digest(state_->s); }

std::string Hex64(uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

StatusOr<uint64_t> HashFile(const std::filesystem::path& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rbe"), &std::fclose);
  if (!f) return IoError("'" + path.string() + "': cannot open: " + std::strerror(errno));
  std::vector<unsigned char> block(4u << 20);
  Xxh64 h;
  size_t n = 0;
  while ((n = std::fread(block.data(), 1, block.size(), f.get())) > 0) h.Update(block.data(), n);
  if (std::ferror(f.get())) return IoError("'" + path.string() + "': read error");
  return h.Digest();
}

}  // namespace geomocap::cli
