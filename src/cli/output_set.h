// The outputs of one command, checked before any work and committed together, all or none.
//
// Every geomocap command that writes files declares them here, with the inputs they must not
// be, then calls Open() before its first frame and Commit() after its last:
//
//   OutputSet outputs;
//   outputs.AddInput(args.input);
//   AtomicFile* bvh = outputs.AddFile(args.bvh, "-o");
//   media::VideoWriter* overlay = outputs.AddVideo(args.overlay, "--overlay");
//   if (Status s = outputs.Open(); !s.ok()) return Fail("capture", s);   // nothing written yet
//   ... the work, writing into *bvh, opening and filling *overlay ...
//   if (Status s = outputs.Commit(); !s.ok()) return Fail("capture", s); // every output, or none
//
// Open() refuses, before anything is created:
//  - a destination that exists and is not a regular file: a directory (the errno's own words,
//    "Is a directory"), a device node such as /dev/null, a FIFO, a socket; renaming over one
//    would replace the node itself (as root, the machine's /dev/null);
//  - an output that is the same file as an input, or as another output: compared by device and
//    inode once links are resolved (a hard link, a symbolic link, "./in.avi" and "in.avi" are
//    all caught), and by resolved path for outputs that do not exist yet;
//  - an output whose folder does not exist, is not a folder or cannot be written (the errno's
//    words: "No such file or directory", "Not a directory", "Permission denied").
// Then it opens every file (its temporary file created beside it, which proves the folder
// writable as root too) and creates the output folders.
//
// Commit() first finishes every file (flushed and closed: a full disk shows here), so that a
// write error leaves no output at all; then closes the videos and renames every file into
// place; should a rename fail, those already renamed are removed. A set destroyed without a
// successful Commit() removes every temporary file, the files written into its output folders
// and the folders it created. Not thread-safe: one set per command run.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "geomocap/core/atomic_file.h"
#include "geomocap/core/status.h"
#include "geomocap/media/video.h"

namespace geomocap::cli {

// A file written by another writer (an exporter, pipeline::WriteRetargeted, an image encoder):
// it writes `temp` (same folder and extension as the destination), sets `written`, and the set
// renames it with the others. Unwritten, it is removed.
struct ExternalOutput {
  std::filesystem::path path;  // the destination
  std::filesystem::path temp;  // what the writer writes
  bool written = false;
};

// `status` with every mention of `out.temp` replaced by `out.path`: a writer's error names the
// file it was given, which the user never named.
Status NamingDestination(const Status& status, const ExternalOutput& out);

// A folder filled file by file (segment's masks, track's overlay pictures).
class OutputFolder {
 public:
  const std::filesystem::path& path() const { return path_; }
  // Records a file written into the folder: removed again unless the set is committed.
  void Added(const std::filesystem::path& file) { files_.push_back(file); }

 private:
  friend class OutputSet;
  std::filesystem::path path_;
  std::string option_;
  bool keep_on_failure_ = false;
  bool created_ = false;
  std::vector<std::filesystem::path> files_;
};

class OutputSet {
 public:
  OutputSet();
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // An input no output may be. A path that does not exist (or empty) is ignored: its reader
  // reports it.
  void AddInput(const std::filesystem::path& path);

  // The outputs. `option` names the command-line option in messages ("--report"). An empty
  // path declares nothing and returns nullptr: the option was not given.
  AtomicFile* AddFile(const std::filesystem::path& path, std::string option);
  ExternalOutput* AddExternal(const std::filesystem::path& path, std::string option);
  // Checked by Open(); the command opens the writer when it knows the frame size; Commit()
  // closes it (an unopened one writes nothing).
  media::VideoWriter* AddVideo(const std::filesystem::path& path, std::string option);
  // `keep_on_failure`: debug pictures, kept even when the run fails (the folder is checked
  // like any output, and never removed).
  OutputFolder* AddFolder(const std::filesystem::path& path, std::string option, bool keep_on_failure = false);

  // The checks above, then every file opened and every folder created. On an error nothing
  // is left (the temporary files made so far are removed).
  Status Open();

  // Every output into place, or none. Leaves the set empty either way.
  Status Commit();

  // Everything removed, as the destructor does (an interrupted run).
  void Abandon();

 private:
  struct Output;
  struct Identity {
    bool exists = false;
    dev_t dev = 0;
    ino_t ino = 0;
    std::string resolved;  // the absolute path, links resolved as far as it exists
  };
  static Identity Identify(const std::filesystem::path& path);
  Status CheckOne(const Output& out) const;

  std::vector<std::pair<std::filesystem::path, Identity>> inputs_;
  std::vector<std::unique_ptr<Output>> outputs_;
  bool opened_ = false;
};

}  // namespace geomocap::cli
