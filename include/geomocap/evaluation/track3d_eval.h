// Two-view 3D tracking (pipeline/track3d.h) scored against a rendered sequence's 3D truth
// (`geomocap track3d --eval`).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/pipeline/track3d.h"

namespace geomocap::pipeline {

struct Track3dLabelError {
  std::string label;
  long samples = 0;
  double median_cm = 0, p90_cm = 0;
};

struct Track3dEvalResult {
  std::vector<Track3dLabelError> rows;  // head, hands, feet
  long frames = 0;
  long both = 0, one_view = 0, held = 0, key_frames = 0;  // point counts by source
};

// Runs the two views' masks/ through the fusion and compares each point with truth.json's 3D
// end of its extremity (roles_3d: head top, hand tips, toe tips), in cm for a subject of
// `height_m`. The fusion is uncalibrated, so each frame is aligned by the translation that
// best fits its points (their mean offset) before the errors are taken.
StatusOr<Track3dEvalResult> EvaluateTrack3d(const std::filesystem::path& front_view, const std::filesystem::path& side_view,
                                            const Track3dOptions& options, double height_m);

}  // namespace geomocap::pipeline
