#include "geomocap/core/atomic_file.h"
#include "geomocap/core/temporary_files.h"

#include <signal.h>
#include <sys/stat.h>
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

const char* KindOf(mode_t mode) {
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

Status CheckReplaceable(const std::filesystem::path& final_path) {
  struct stat st {};
  if (::stat(final_path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return Status::Ok();  // nothing there, or a file
  if (S_ISDIR(st.st_mode)) return IoError("cannot write output file '" + final_path.string() + "': " + std::strerror(EISDIR));
  return IoError("cannot write output file '" + final_path.string() + "': it is " + KindOf(st.st_mode) +
                 ", not a regular file (refusing to replace it)");
}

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
  std::filesystem::path temp = dir.empty() ? std::filesystem::path(name) : dir / name;
  RememberTemporary(temp);  // for a signal handler that must remove it when the process dies at once
  return temp;
}

std::vector<std::filesystem::path> RemoveStaleTemporaries(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> removed;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    // ".STEM.tmp-PID-N.EXT": the pid is the run of digits after the last ".tmp-".
    const std::string name = entry.path().filename().string();
    const size_t at = name.rfind(".tmp-");
    if (name.empty() || name[0] != '.' || at == std::string::npos || at == 0) continue;
    size_t end = at + 5;
    long pid = 0;
    while (end < name.size() && name[end] >= '0' && name[end] <= '9' && pid < 100000000) pid = pid * 10 + (name[end++] - '0');
    if (end == at + 5 || end >= name.size() || name[end] != '-' || pid <= 0) continue;
    size_t n_end = end + 1;
    while (n_end < name.size() && name[n_end] >= '0' && name[n_end] <= '9') ++n_end;
    if (n_end == end + 1) continue;
    std::error_code fe;
    if (!entry.is_regular_file(fe)) continue;
    // Alive: signal 0 reaches it, or it exists under another user (EPERM).
    if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM) continue;
    if (std::filesystem::remove(entry.path(), fe)) removed.push_back(entry.path());
  }
  return removed;
}

Status CommitTemporary(const std::filesystem::path& temp, const std::filesystem::path& final_path) {
  std::error_code ec;
  // Checked again here: a node may have appeared since the output was opened.
  if (Status s = CheckReplaceable(final_path); !s.ok()) {
    std::filesystem::remove(temp, ec);
    return s;
  }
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
  GEOMOCAP_RETURN_IF_ERROR(CheckReplaceable(final_path));
  final_path_ = final_path;
  temp_path_ = TemporaryPathFor(final_path);
  write_failed_ = false;
  write_errno_ = 0;
  finished_ = false;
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

Status AtomicFile::Finish() {
  if (finished_) return Status::Ok();
  if (file_ == nullptr) return InternalError("AtomicFile::Finish without a successful Open");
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
  finished_ = true;
  return Status::Ok();
}

Status AtomicFile::Commit() {
  GEOMOCAP_RETURN_IF_ERROR(Finish());
  Status status = CommitTemporary(temp_path_, final_path_);
  temp_path_.clear();
  finished_ = false;
  return status;
}

void AtomicFile::Abandon() {
  finished_ = false;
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
