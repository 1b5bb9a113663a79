// What every per-frame mask command sets up before its loop: the mask sequence, the debug
// folder, and the atomic CSV output with its header already written.
#pragma once

#include <memory>
#include <string>

#include "geomocap/core/atomic_file.h"
#include "geomocap/core/status.h"
#include "geomocap/media/image_sequence.h"

namespace geomocap::cli {

struct MaskRun {
  std::unique_ptr<media::MaskSequence> sequence;
  AtomicFile csv;  // abandoned (nothing written) unless the command commits it
};

// Lists `masks` (dir, glob or file), creates `debug_dir` when given, opens `out` through a
// temporary file and writes `csv_header` and a newline. Errors name the path.
Status OpenMaskRun(const std::string& masks, const std::string& out, const std::string& debug_dir,
                   const std::string& csv_header, MaskRun* run);

}  // namespace geomocap::cli
