#include "mask_run.h"

namespace geomocap::cli {

Status ListMaskRun(const std::string& masks, const std::string& out, const std::string& debug_dir, MaskRun* run) {
  GEOMOCAP_ASSIGN_OR_RETURN(auto files, media::ListImageFiles(masks));
  run->sequence = std::make_unique<media::MaskSequence>(std::move(files));
  run->outputs.AddInput(masks);
  for (size_t i = 0; i < run->sequence->size(); ++i) run->outputs.AddInput(run->sequence->path(i));
  run->csv = run->outputs.AddFile(out, "--out");
  run->debug = run->outputs.AddFolder(debug_dir, "--debug-dir", /*keep_on_failure=*/true);
  return Status::Ok();
}

Status MaskRun::Open(const std::string& csv_header) {
  GEOMOCAP_RETURN_IF_ERROR(outputs.Open());
  if (csv != nullptr) {
    csv->Write(csv_header);
    csv->Write("\n");
  }
  return Status::Ok();
}

}  // namespace geomocap::cli
