#include "mask_run.h"

#include <filesystem>
#include <system_error>

namespace geomocap::cli {

Status OpenMaskRun(const std::string& masks, const std::string& out, const std::string& debug_dir,
                   const std::string& csv_header, MaskRun* run) {
  GEOMOCAP_ASSIGN_OR_RETURN(auto files, media::ListImageFiles(masks));
  run->sequence = std::make_unique<media::MaskSequence>(std::move(files));
  if (!debug_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(debug_dir, ec);
    if (ec) return IoError("cannot create debug directory '" + debug_dir + "': " + ec.message());
  }
  GEOMOCAP_RETURN_IF_ERROR(run->csv.Open(out));
  run->csv.Write(csv_header);
  run->csv.Write("\n");
  return Status::Ok();
}

}  // namespace geomocap::cli
