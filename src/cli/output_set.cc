#include "output_set.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>
#include <utility>

namespace geomocap::cli {

namespace fs = std::filesystem;

struct OutputSet::Output {
  enum class Kind { kFile, kExternal, kVideo, kFolder } kind = Kind::kFile;
  fs::path path;
  std::string option;
  Identity id;
  std::unique_ptr<AtomicFile> file;
  std::unique_ptr<ExternalOutput> external;
  std::unique_ptr<media::VideoWriter> video;
  std::unique_ptr<OutputFolder> folder;

  std::string Named() const { return option + " '" + path.string() + "'"; }
};

namespace {

std::string Errno(int err) { return std::strerror(err); }

// Creates `path` (which must not exist) empty: the temporary file of an output written by
// someone else, made now so that a folder that cannot be written fails before any work.
Status Reserve(const fs::path& path, const fs::path& destination) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return IoError("cannot create output file '" + destination.string() + "': " + Errno(errno));
  ::close(fd);
  return Status::Ok();
}

// The folder a file is created in: it must exist, be a folder and be writable.
Status CheckParent(const fs::path& path) {
  fs::path parent = path.parent_path();
  if (parent.empty()) parent = ".";
  struct stat st {};
  if (::stat(parent.c_str(), &st) != 0) return IoError("cannot create output file '" + path.string() + "': " + Errno(errno));
  if (!S_ISDIR(st.st_mode)) return IoError("cannot create output file '" + path.string() + "': " + Errno(ENOTDIR));
  if (::access(parent.c_str(), W_OK | X_OK) != 0) return IoError("cannot create output file '" + path.string() + "': " + Errno(errno));
  return Status::Ok();
}

}  // namespace

Status NamingDestination(const Status& status, const ExternalOutput& out) {
  if (status.ok() || out.temp.empty()) return status;
  std::string message = status.message();
  const std::string from = out.temp.string(), to = out.path.string();
  for (size_t at = message.find(from); at != std::string::npos; at = message.find(from, at + to.size())) message.replace(at, from.size(), to);
  return Status(status.code(), message);
}

OutputSet::OutputSet() = default;
OutputSet::~OutputSet() { Abandon(); }

OutputSet::Identity OutputSet::Identify(const fs::path& path) {
  Identity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
  }
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  const fs::path resolved = fs::weakly_canonical(ec ? path : absolute, ec);
  id.resolved = (ec ? absolute.lexically_normal() : resolved).string();
  return id;
}

void OutputSet::AddInput(const fs::path& path) {
  if (path.empty()) return;
  Identity id = Identify(path);
  if (id.exists) inputs_.emplace_back(path, std::move(id));
}

AtomicFile* OutputSet::AddFile(const fs::path& path, std::string option) {
  if (path.empty()) return nullptr;
  auto out = std::make_unique<Output>();
  out->kind = Output::Kind::kFile;
  out->path = path;
  out->option = std::move(option);
  out->file = std::make_unique<AtomicFile>();
  outputs_.push_back(std::move(out));
  return outputs_.back()->file.get();
}

ExternalOutput* OutputSet::AddExternal(const fs::path& path, std::string option) {
  if (path.empty()) return nullptr;
  auto out = std::make_unique<Output>();
  out->kind = Output::Kind::kExternal;
  out->path = path;
  out->option = std::move(option);
  out->external = std::make_unique<ExternalOutput>();
  out->external->path = path;
  outputs_.push_back(std::move(out));
  return outputs_.back()->external.get();
}

media::VideoWriter* OutputSet::AddVideo(const fs::path& path, std::string option) {
  if (path.empty()) return nullptr;
  auto out = std::make_unique<Output>();
  out->kind = Output::Kind::kVideo;
  out->path = path;
  out->option = std::move(option);
  out->video = std::make_unique<media::VideoWriter>();
  outputs_.push_back(std::move(out));
  return outputs_.back()->video.get();
}

OutputFolder* OutputSet::AddFolder(const fs::path& path, std::string option, bool keep_on_failure) {
  if (path.empty()) return nullptr;
  auto out = std::make_unique<Output>();
  out->kind = Output::Kind::kFolder;
  out->path = path;
  out->option = std::move(option);
  out->folder = std::make_unique<OutputFolder>();
  out->folder->path_ = path;
  out->folder->option_ = out->option;
  out->folder->keep_on_failure_ = keep_on_failure;
  outputs_.push_back(std::move(out));
  return outputs_.back()->folder.get();
}

Status OutputSet::CheckOne(const Output& out) const {
  if (out.kind == Output::Kind::kFolder) {
    struct stat st {};
    if (::stat(out.path.c_str(), &st) != 0) return Status::Ok();  // created by Open(), which reports why it cannot be
    if (!S_ISDIR(st.st_mode)) {
      return IoError("cannot create output folder '" + out.path.string() + "': it exists and is not a folder");
    }
    if (::access(out.path.c_str(), W_OK | X_OK) != 0) {
      return IoError("cannot write into output folder '" + out.path.string() + "': " + Errno(errno));
    }
    return Status::Ok();
  }
  GEOMOCAP_RETURN_IF_ERROR(CheckReplaceable(out.path));
  return CheckParent(out.path);
}

Status OutputSet::Open() {
  Abandon();  // a second Open() starts again
  for (auto& out : outputs_) out->id = Identify(out->path);
  for (size_t i = 0; i < outputs_.size(); ++i) {
    const Output& out = *outputs_[i];
    GEOMOCAP_RETURN_IF_ERROR(CheckOne(out));
    for (const auto& [path, id] : inputs_) {
      if (out.id.exists && out.id.dev == id.dev && out.id.ino == id.ino) {
        return InvalidArgumentError(out.Named() + " is the input '" + path.string() +
                                    "' (the same file): writing it would destroy the input");
      }
    }
    for (size_t j = 0; j < i; ++j) {
      const Output& other = *outputs_[j];
      const bool same_node = out.id.exists && other.id.exists && out.id.dev == other.id.dev && out.id.ino == other.id.ino;
      if (same_node || out.id.resolved == other.id.resolved) {
        return InvalidArgumentError(other.Named() + " and " + out.Named() + " are the same file: one output would overwrite the other");
      }
    }
  }
  // Then every output made ready, in order; a failure leaves nothing (Abandon()).
  for (auto& out : outputs_) {
    Status s = Status::Ok();
    switch (out->kind) {
      case Output::Kind::kFile:
        s = out->file->Open(out->path);
        break;
      case Output::Kind::kExternal:
        out->external->temp = TemporaryPathFor(out->path);
        out->external->written = false;
        s = Reserve(out->external->temp, out->path);
        if (!s.ok()) out->external->temp.clear();
        break;
      case Output::Kind::kVideo: {
        // The writer opens when the frame size is known; its folder is tried now.
        const fs::path probe = TemporaryPathFor(out->path);
        s = Reserve(probe, out->path);
        std::error_code ec;
        if (s.ok()) fs::remove(probe, ec);
        break;
      }
      case Output::Kind::kFolder: {
        std::error_code ec;
        OutputFolder& f = *out->folder;
        f.created_ = !fs::exists(f.path_, ec);
        fs::create_directories(f.path_, ec);
        if (ec) {
          f.created_ = false;
          s = IoError("cannot create output folder '" + f.path_.string() + "': " + ec.message());
        }
        break;
      }
    }
    if (!s.ok()) {
      Abandon();
      return s;
    }
  }
  opened_ = true;
  return Status::Ok();
}

Status OutputSet::Commit() {
  if (!opened_) return InternalError("OutputSet::Commit without a successful Open");
  // 1. Every file complete and closed: a write error (a full disk) leaves no output at all.
  for (auto& out : outputs_) {
    if (out->kind != Output::Kind::kFile) continue;
    if (Status s = out->file->Finish(); !s.ok()) {
      Abandon();
      return s;
    }
  }
  // 2. The videos closed (each renames itself), then every other file renamed into place; a
  // failure takes back those already in place.
  std::vector<fs::path> placed;
  auto undo = [&](Status s) {
    std::error_code ec;
    for (const fs::path& p : placed) fs::remove(p, ec);
    Abandon();
    return s;
  };
  for (auto& out : outputs_) {
    if (out->kind != Output::Kind::kVideo || !out->video->is_open()) continue;
    if (Status s = out->video->Close(); !s.ok()) return undo(std::move(s));
    placed.push_back(out->path);
  }
  for (auto& out : outputs_) {
    if (out->kind == Output::Kind::kExternal && out->external->written) {
      Status s = CommitTemporary(out->external->temp, out->path);
      out->external->temp.clear();
      if (!s.ok()) return undo(std::move(s));
      placed.push_back(out->path);
    } else if (out->kind == Output::Kind::kFile) {
      if (Status s = out->file->Commit(); !s.ok()) return undo(std::move(s));
      placed.push_back(out->path);
    }
  }
  for (auto& out : outputs_) {
    if (out->kind != Output::Kind::kFolder) continue;
    out->folder->files_.clear();  // kept, and the folder too
    out->folder->created_ = false;
  }
  Abandon();  // unwritten external temporaries
  return Status::Ok();
}

void OutputSet::Abandon() {
  std::error_code ec;
  for (auto& out : outputs_) {
    switch (out->kind) {
      case Output::Kind::kFile:
        out->file->Abandon();
        break;
      case Output::Kind::kExternal:
        if (!out->external->temp.empty()) fs::remove(out->external->temp, ec);
        out->external->temp.clear();
        out->external->written = false;
        break;
      case Output::Kind::kVideo:
        out->video->Abandon();
        break;
      case Output::Kind::kFolder: {
        OutputFolder& f = *out->folder;
        if (!f.keep_on_failure_) {
          for (const fs::path& p : f.files_) fs::remove(p, ec);
          if (f.created_ && fs::is_empty(f.path_, ec)) fs::remove(f.path_, ec);
        }
        f.files_.clear();
        f.created_ = false;
        break;
      }
    }
  }
  opened_ = false;
}

}  // namespace geomocap::cli
