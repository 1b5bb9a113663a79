// Writing output files so that a failure or an interruption never leaves a partial file.
//
// Every output goes to a temporary file beside its destination (same directory, so the
// final rename is atomic on POSIX filesystems) and is renamed into place only once it is
// complete. An AtomicFile that is destroyed without Commit() removes its temporary file.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "geomocap/core/status.h"

namespace geomocap {

// A temporary path beside `final_path`, keeping its extension (so that writers that choose the
// format from the extension, such as cv::imwrite, still work): "dir/.name.tmp-<pid>-<n>.ext".
std::filesystem::path TemporaryPathFor(const std::filesystem::path& final_path);

// Renames `temp` onto `final_path`; on failure removes `temp` and names both in the error.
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

  // Flushes, closes and renames into place. Reports write errors naming the file; a full disk
  // or a file-size limit (ENOSPC, EFBIG, EDQUOT) as "disk full or file too large". On any
  // error the temporary file is removed.
  Status Commit();

  // Closes and removes the temporary file; the destination is left untouched.
  void Abandon();

  const std::filesystem::path& final_path() const { return final_path_; }

 private:
  std::FILE* file_ = nullptr;
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  bool write_failed_ = false;
  int write_errno_ = 0;  // errno of the first failed write, reported by Commit()
};

// Writes `bytes` to `path` through an AtomicFile.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace geomocap
