#include "geomocap/core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

namespace geomocap {
namespace {

// What a failed create or write tells the user: a full disk and a file-size limit (ulimit -f,
// RLIMIT_FSIZE with SIGXFSZ ignored) say so in words, as a quota does.
std::string WriteErrorText(int err) {
  const std::string text = std::strerror(err);
  if (err == ENOSPC || err == EFBIG || err == EDQUOT) return "disk full or file too large (" + text + ")";
  return text;
}

}  // namespace

std::filesystem::path TemporaryPathFor(const std::filesystem::path& final_path) {
  // A process-wide counter keeps names unique when threads write beside each other.
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path dir = final_path.parent_path();
  // Built by appends: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.
  std::string name(".");
  name += final_path.stem().string();
  name += ".tmp-";
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(counter.fetch_add(1));
  name += final_path.extension().string();
  return dir.empty() ? std::filesystem::path(name) : dir / name;
}

Status CommitTemporary(const std::filesystem::path& temp, const std::filesystem::path& final_path) {
  std::error_code ec;
  std::filesystem::rename(temp, final_path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    return IoError("cannot move the finished output into place at '" + final_path.string() +
                   "': " + ec.message());
  }
  return Status::Ok();
}

AtomicFile::~AtomicFile() { Abandon(); }

Status AtomicFile::Open(const std::filesystem::path& final_path) {
  Abandon();
  final_path_ = final_path;
  temp_path_ = TemporaryPathFor(final_path);
  write_failed_ = false;
  write_errno_ = 0;
  file_ = std::fopen(temp_path_.c_str(), "wb");
  if (file_ == nullptr) {
    const std::string why = WriteErrorText(errno);
    temp_path_.clear();
    return IoError("cannot create output file '" + final_path.string() + "': " + why);
  }
  return Status::Ok();
}

void AtomicFile::Write(std::string_view bytes) {
  if (file_ == nullptr || write_failed_ || bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    write_failed_ = true;
    write_errno_ = errno;  // read now: later calls may overwrite errno before Commit() reports it
  }
}

Status AtomicFile::Commit() {
  if (file_ == nullptr) return InternalError("AtomicFile::Commit without a successful Open");
  int err = write_failed_ ? (write_errno_ != 0 ? write_errno_ : EIO) : 0;
  if (std::fflush(file_) != 0 && err == 0) err = errno;
  if (std::fclose(file_) != 0 && err == 0) err = errno;
  file_ = nullptr;
  if (err != 0) {
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);
    temp_path_.clear();
    return IoError("cannot write output file '" + final_path_.string() + "': " + WriteErrorText(err));
  }
  Status status = CommitTemporary(temp_path_, final_path_);
  temp_path_.clear();
  return status;
}

void AtomicFile::Abandon() {
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (!temp_path_.empty()) {
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);
    temp_path_.clear();
  }
}

Status WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFile file;
  GEOMOCAP_RETURN_IF_ERROR(file.Open(path));
  file.Write(bytes);
  return file.Commit();
}

}  // namespace geomocap
