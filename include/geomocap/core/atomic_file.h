// Writing output files so that a failure or an interruption never leaves a partial file.
//
// Every output goes to a temporary file beside its destination (same directory, so the
// final rename is atomic on POSIX filesystems) and is renamed into place only once it is
// complete. An AtomicFile that is destroyed without Commit() removes its temporary file.
//
// Only a regular file (or nothing) is ever replaced: a destination that is a directory, a
// device node (/dev/null), a FIFO or a socket is refused when the file is opened and again
// just before the rename, since renaming over it would replace the node itself (as root,
// the machine's /dev/null) and a write "to" a device would never reach it.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/core/status.h"

namespace geomocap {

// A temporary path beside `final_path`, keeping its extension (so that writers that choose the
// format from the extension, such as cv::imwrite, still work): "dir/.name.tmp-<pid>-<n>.ext".
std::filesystem::path TemporaryPathFor(const std::filesystem::path& final_path);

// Removes from `dir` (not recursively) the temporary files TemporaryPathFor names whose process
// no longer runs: what a SIGKILL, a power cut or a crash left. A file whose process still runs
// (this one, or another geomocap writing into the same folder) is kept. Returns the files
// removed; errors (an unreadable folder) remove nothing more and are not reported.
std::vector<std::filesystem::path> RemoveStaleTemporaries(const std::filesystem::path& dir);

// Ok when `final_path` does not exist or is a regular file (links followed); otherwise an
// IoError "cannot write output file 'PATH': ..." saying what is there (a directory: the
// errno's own words, "Is a directory"; a device, a FIFO, a socket: that it is not a regular
// file and is not replaced).
Status CheckReplaceable(const std::filesystem::path& final_path);

// Renames `temp` onto `final_path` (refused when CheckReplaceable fails); on failure removes
// `temp` and names both in the error.
Status CommitTemporary(const std::filesystem::path& temp, const std::filesystem::path& final_path);

class AtomicFile {
 public:
  AtomicFile() = default;
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Creates the temporary file. Fails (naming the path) when the directory does not exist or
  // is not writable.
  Status Open(const std::filesystem::path& final_path);

  // Buffered writes; errors are sticky and reported by Commit().
  void Write(std::string_view bytes);

  // Flushes and closes the temporary file, which stays until Commit() or Abandon(): the first
  // half of Commit(), for a group of outputs that are all finished before any is renamed
  // (cli::OutputSet). Reports write errors as Commit() does; on an error the temporary file
  // is removed.
  Status Finish();

  // Finishes (unless done) and renames into place. Reports write errors naming the file; a
  // full disk or a file-size limit (ENOSPC, EFBIG, EDQUOT) as "disk full or file too large".
  // On any error the temporary file is removed.
  Status Commit();

  // Closes and removes the temporary file; the destination is left untouched.
  void Abandon();

  const std::filesystem::path& final_path() const { return final_path_; }

 private:
  std::FILE* file_ = nullptr;
  bool finished_ = false;  // Finish() succeeded: the temporary file is complete and closed
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  bool write_failed_ = false;
  int write_errno_ = 0;  // errno of the first failed write, reported by Commit()
};

// Writes `bytes` to `path` through an AtomicFile.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace geomocap
