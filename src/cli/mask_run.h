// What every per-frame mask command sets up before its loop: the mask sequence (its folder and
// files the inputs no output may be), the outputs checked and opened together (OutputSet), and
// the CSV output with its header already written.
#pragma once

#include <memory>
#include <string>

#include "geomocap/core/atomic_file.h"
#include "geomocap/core/status.h"
#include "geomocap/media/image_sequence.h"
#include "output_set.h"

namespace geomocap::cli {

struct MaskRun {
  std::unique_ptr<media::MaskSequence> sequence;
  OutputSet outputs;           // add the command's other outputs (and inputs) before Open()
  AtomicFile* csv = nullptr;   // --out; nothing written unless the command commits the set
  OutputFolder* debug = nullptr;  // --debug-dir when given: pictures kept even on a failure

  // Every output checked and opened (OutputSet::Open), then the CSV header and a newline.
  Status Open(const std::string& csv_header);
};

// Lists `masks` (dir, glob or file) into `run->sequence`, declares them (the folder and each
// file) inputs, and declares `out` ("--out") and `debug_dir` ("--debug-dir", when given) as
// outputs. Errors name the path.
Status ListMaskRun(const std::string& masks, const std::string& out, const std::string& debug_dir, MaskRun* run);

}  // namespace geomocap::cli
